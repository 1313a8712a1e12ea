//! Particle snapshots for ParaView: VTK XML PolyData (`.vtp`), one vertex per sphere, with the
//! radius (m), velocity (m/s), angular velocity (rad/s) and stable id as point data.

use std::io;
use std::path::Path;

use scree_core::Particles;
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, PolyDataPiece, Version, VertexNumbers, Vtk,
};

/// Writes `particles` to `path` (a `.vtp` file), atomically: the file appears whole or not at all.
pub fn write_particles_vtp(path: impl AsRef<Path>, particles: &Particles) -> io::Result<()> {
    let path = path.as_ref();
    let n = particles.len() as u64;
    let xyz =
        |a: &[scree_core::Vec4]| -> Vec<f64> { a.iter().flat_map(|v| [v.x, v.y, v.z]).collect() };
    let piece = PolyDataPiece {
        points: xyz(&particles.position).into(),
        verts: Some(VertexNumbers::XML {
            connectivity: (0..n).collect(),
            offsets: (1..=n).collect(),
        }),
        lines: None,
        polys: None,
        strips: None,
        data: Attributes {
            point: vec![
                Attribute::scalars("radius", 1)
                    .with_data(particles.position.iter().map(|p| p.w).collect::<Vec<f64>>()),
                Attribute::vectors("velocity").with_data(xyz(&particles.velocity)),
                Attribute::vectors("angular_velocity").with_data(xyz(&particles.angular_velocity)),
                Attribute::scalars("id", 1).with_data(particles.id.clone()),
                // 1 for a kinematic sphere (glued to a wall), 0 for a free one.
                Attribute::scalars("kinematic", 1).with_data(
                    (0..particles.len())
                        .map(|i| u8::from(particles.is_kinematic(i)))
                        .collect::<Vec<u8>>(),
                ),
            ],
            cell: Vec::new(),
        },
    };
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: String::from("scree particles"),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(piece),
        file_path: None,
    };
    scree_core::write_atomic_with(path, |tmp| {
        vtk.export(tmp)
            .map_err(|e| io::Error::other(format!("cannot write {}: {e}", path.display())))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use scree_core::{ParticleInit, Vec3};

    #[test]
    fn writes_a_polydata_file_with_every_particle() {
        let mut p = Particles::default();
        for k in 0..3 {
            p.push(ParticleInit {
                position: Vec3::new(k as f64, 0.5, -0.25),
                velocity: Vec3::X,
                angular_velocity: Vec3::Z,
                radius: 0.1,
                density: 1000.0,
            });
        }
        let dir = std::env::temp_dir().join(format!("scree-vtp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.vtp");
        write_particles_vtp(&path, &p).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("PolyData") && text.contains("NumberOfPoints=\"3\""),
            "{text}"
        );
        for name in ["radius", "velocity", "angular_velocity", "id"] {
            assert!(text.contains(&format!("Name=\"{name}\"")), "{name}");
        }
        std::fs::remove_dir_all(dir).unwrap();
    }
}
