//! Reading particle snapshots back for analysis: scree's own `.vtp` files and LAMMPS/LIGGGHTS
//! text dumps, turned into the drum's frame (axis z, up y) by [`FrameAxes`].

use std::io::{self, BufRead, BufReader};
use std::path::{Path, PathBuf};

use scree_core::{ParticleInit, Particles, Real, Vec3};
use vtkio::model::{Attribute, DataSet, Vtk};

/// A coordinate axis of the snapshots' frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

impl Axis {
    /// The unit vector along the axis.
    pub fn unit(self) -> Vec3 {
        match self {
            Self::X => Vec3::X,
            Self::Y => Vec3::Y,
            Self::Z => Vec3::Z,
        }
    }
}

/// How the snapshots' frame maps onto the drum's: `axis` is the drum's axis in the snapshots,
/// `up` the direction opposite to gravity; the drum's x is up × axis (a right-handed frame).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameAxes {
    axis: Axis,
    up: Axis,
}

impl FrameAxes {
    /// The mapping of drum axis `axis` and up direction `up`; an error when they coincide.
    pub fn new(axis: Axis, up: Axis) -> Result<Self, String> {
        if axis == up {
            return Err(format!(
                "the drum's axis and the up direction are both {axis:?}: they must differ"
            ));
        }
        Ok(Self { axis, up })
    }

    /// `v` (a position in m or a velocity in m/s, in the snapshots' frame) in the drum's frame.
    pub fn to_drum(&self, v: Vec3) -> Vec3 {
        let (a, u) = (self.axis.unit(), self.up.unit());
        Vec3::new(v.dot(u.cross(a)), v.dot(u), v.dot(a))
    }
}

impl Default for FrameAxes {
    /// scree's own frame: axis z, up y.
    fn default() -> Self {
        Self {
            axis: Axis::Z,
            up: Axis::Y,
        }
    }
}

/// Where a frame comes from: a file, and the frame's step in it.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSource {
    /// The file.
    pub path: PathBuf,
    /// Step of the frame (from the file name of a scree `.vtp`, the TIMESTEP of a dump).
    pub step: u64,
}

fn bad_data(path: &Path, message: impl std::fmt::Display) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {message}", path.display()),
    )
}

/// The step of a scree snapshot from its file name, `particles_<step>.vtp`.
pub fn vtp_step(path: &Path) -> io::Result<u64> {
    path.file_stem()
        .and_then(|s| s.to_str())
        .and_then(|s| s.strip_prefix("particles_"))
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            bad_data(
                path,
                "not a scree snapshot name (particles_<step>.vtp): its time is unknown",
            )
        })
}

/// Reads a scree `.vtp` snapshot ([`crate::write_particles_vtp`]): the free spheres' centres,
/// radii, velocities and angular velocities, mapped by `axes`; `density` (kg/m³) gives their
/// masses.
pub fn read_particles_vtp(path: &Path, axes: FrameAxes, density: Real) -> io::Result<Particles> {
    let vtk = Vtk::import(path).map_err(|e| bad_data(path, e))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err(bad_data(path, "not PolyData"));
    };
    let piece = pieces
        .into_iter()
        .next()
        .ok_or_else(|| bad_data(path, "no piece"))?
        .into_loaded_piece_data(Some(path))
        .map_err(|e| bad_data(path, e))?;
    let points: Vec<Real> = piece
        .points
        .cast_into()
        .ok_or_else(|| bad_data(path, "points are not numbers"))?;
    let mut arrays = std::collections::HashMap::new();
    for attribute in piece.data.point {
        if let Attribute::DataArray(a) = attribute {
            let values: Option<Vec<Real>> = a.data.cast_into();
            if let Some(v) = values {
                arrays.insert(a.name, v);
            }
        }
    }
    let n = points.len() / 3;
    let array = |name: &str, width: usize| -> io::Result<&Vec<Real>> {
        let a = arrays
            .get(name)
            .ok_or_else(|| bad_data(path, format!("no point array `{name}`")))?;
        if a.len() != n * width {
            return Err(bad_data(
                path,
                format!("`{name}` has {} values for {n} points", a.len()),
            ));
        }
        Ok(a)
    };
    let (radius, velocity, spin) = (
        array("radius", 1)?,
        array("velocity", 3)?,
        array("angular_velocity", 3)?,
    );
    let kinematic = arrays.get("kinematic");
    let at = |a: &[Real], i: usize| Vec3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
    let mut particles = Particles::default();
    for (i, &r) in radius.iter().enumerate() {
        if kinematic.is_some_and(|k| k.get(i).is_some_and(|&k| k != 0.0)) {
            continue;
        }
        particles.push(ParticleInit {
            position: axes.to_drum(at(&points, i)),
            velocity: axes.to_drum(at(velocity, i)),
            angular_velocity: axes.to_drum(at(spin, i)),
            radius: r,
            density,
        });
    }
    Ok(particles)
}

/// The columns of a dump's `ITEM: ATOMS` line that the analysis reads.
#[derive(Debug, Clone, Copy)]
struct DumpColumns {
    position: [usize; 3],
    velocity: [usize; 3],
    spin: Option<[usize; 3]>,
    radius: Option<usize>,
    count: usize,
}

impl DumpColumns {
    fn parse(path: &Path, header: &str) -> io::Result<Self> {
        let names: Vec<&str> = header.split_whitespace().collect();
        let find = |name: &str| names.iter().position(|&n| n == name);
        let need = |name: &str| {
            find(name).ok_or_else(|| {
                bad_data(
                    path,
                    format!(
                        "the dump has no `{name}` column (ITEM: ATOMS {header}); it needs id x y z vx vy vz (unscaled, unwrapped as written)"
                    ),
                )
            })
        };
        let spin = match (find("omegax"), find("omegay"), find("omegaz")) {
            (Some(a), Some(b), Some(c)) => Some([a, b, c]),
            _ => None,
        };
        Ok(Self {
            position: [need("x")?, need("y")?, need("z")?],
            velocity: [need("vx")?, need("vy")?, need("vz")?],
            spin,
            radius: find("radius"),
            count: names.len(),
        })
    }
}

/// The frames of a LAMMPS/LIGGGHTS text dump (`dump custom`, several frames per file allowed):
/// their TIMESTEPs, in file order, without reading the atoms.
pub fn dump_steps(path: &Path) -> io::Result<Vec<u64>> {
    let file = std::fs::File::open(path)?;
    let mut steps = Vec::new();
    let mut lines = BufReader::new(file).lines();
    while let Some(line) = lines.next() {
        if line?.trim() == "ITEM: TIMESTEP" {
            let value = lines
                .next()
                .transpose()?
                .ok_or_else(|| bad_data(path, "TIMESTEP without a value"))?;
            steps.push(
                value
                    .trim()
                    .parse()
                    .map_err(|_| bad_data(path, format!("TIMESTEP `{value}` is not a step")))?,
            );
        }
    }
    if steps.is_empty() {
        return Err(bad_data(
            path,
            "no `ITEM: TIMESTEP` frame: not a LAMMPS text dump",
        ));
    }
    Ok(steps)
}

/// A LAMMPS/LIGGGHTS text dump, read frame by frame in file order.
pub struct DumpReader {
    path: PathBuf,
    lines: io::Lines<BufReader<std::fs::File>>,
}

impl DumpReader {
    /// Opens the dump at `path`.
    pub fn open(path: &Path) -> io::Result<Self> {
        Ok(Self {
            path: path.to_path_buf(),
            lines: BufReader::new(std::fs::File::open(path)?).lines(),
        })
    }

    /// The dump's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The next frame's TIMESTEP and spheres, `None` at the end of the file: columns by their
    /// names in the `ITEM: ATOMS` line (x y z vx vy vz, and radius and omegax omegay omegaz
    /// where present; `radius` (m) stands in for a missing radius column), mapped by `axes`;
    /// `density` (kg/m³) gives the masses.
    pub fn next_frame(
        &mut self,
        axes: FrameAxes,
        radius: Real,
        density: Real,
    ) -> io::Result<Option<(u64, Particles)>> {
        let Self { path, lines } = self;
        let mut step: Option<u64> = None;
        let mut atoms: Option<usize> = None;
        while let Some(line) = lines.next() {
            let line = line?;
            let line = line.trim();
            if line == "ITEM: TIMESTEP" {
                let value = lines.next().transpose()?.unwrap_or_default();
                step =
                    Some(value.trim().parse().map_err(|_| {
                        bad_data(path, format!("TIMESTEP `{value}` is not a step"))
                    })?);
            } else if line == "ITEM: NUMBER OF ATOMS" {
                let value = lines.next().transpose()?.unwrap_or_default();
                atoms = value.trim().parse().ok();
            } else if let Some(header) = line.strip_prefix("ITEM: ATOMS") {
                let step = step.ok_or_else(|| bad_data(path, "ATOMS before TIMESTEP"))?;
                let n = atoms.ok_or_else(|| bad_data(path, "ATOMS before NUMBER OF ATOMS"))?;
                let columns = DumpColumns::parse(path, header)?;
                let mut particles = Particles::default();
                for row in 0..n {
                    let text = lines.next().transpose()?.ok_or_else(|| {
                        bad_data(path, format!("step {step} ends at atom {row} of {n}"))
                    })?;
                    let values: Vec<Real> = text
                        .split_whitespace()
                        .map(|t| t.parse::<Real>())
                        .collect::<Result<_, _>>()
                        .map_err(|_| {
                            bad_data(path, format!("atom line `{text}` is not numbers"))
                        })?;
                    if values.len() < columns.count {
                        return Err(bad_data(
                            path,
                            format!(
                                "atom line `{text}` has {} of {} columns",
                                values.len(),
                                columns.count
                            ),
                        ));
                    }
                    let v3 = |c: [usize; 3]| Vec3::new(values[c[0]], values[c[1]], values[c[2]]);
                    particles.push(ParticleInit {
                        position: axes.to_drum(v3(columns.position)),
                        velocity: axes.to_drum(v3(columns.velocity)),
                        angular_velocity: columns.spin.map_or(Vec3::ZERO, |c| axes.to_drum(v3(c))),
                        radius: columns.radius.map_or(radius, |c| values[c]),
                        density,
                    });
                }
                return Ok(Some((step, particles)));
            }
        }
        Ok(None)
    }
}
