//! The particle state resident on the GPU, the composed kernels, and how a step is encoded.
//!
//! Every array of the step lives in a storage buffer for the whole run. A step is encoded as
//! seven dispatches on one command encoder (bin, scan, scatter, sort cells, pair forces, wall
//! forces, integrate); steps are submitted [`BATCH_STEPS`] at a time with no readback, and the
//! host reads the particles back only when the CPU needs them (sampling, health checks,
//! checkpoints, impacts): [`GpuState::download`].

use bevy_ecs::prelude::Resource;
use bytemuck::Pod;
use glam::{DVec3, IVec3};
use scree_contact::gpu::GpuLaw;
use scree_core::{Loads, Particles, Real, Vec4};
use scree_walls::{Wall, WallShape};
use wgpu::util::DeviceExt;

use crate::compose::{KernelParts, compose};
use crate::device::{DeviceNeeds, GpuDevice, GpuError};
use crate::layout::{FixedFrame, MaterialBlock, StepParams, WallBlock};

/// Contact-history slots per particle: more than a sphere's contacts in any packing of equal
/// spheres (12); a particle with more contacts stops the run with an error that says so.
pub const HISTORY_SLOTS: u32 = 16;
/// Steps encoded per queue submission.
pub const BATCH_STEPS: u32 = 64;
/// Invocations per workgroup of the per-particle and per-cell kernels.
const WORKGROUP: u32 = 64;
/// Storage buffers the kernels bind (all of `shaders/common.wgsl` but the uniform).
pub const STORAGE_BUFFERS: u32 = 18;
/// Most cells of the grid; coarser cells beyond it.
const MAX_CELLS: u64 = 1 << 24;

struct Buffers {
    params: wgpu::Buffer,
    pos: wgpu::Buffer,
    pos_frac: wgpu::Buffer,
    vel: wgpu::Buffer,
    omega: wgpu::Buffer,
    radius: wgpu::Buffer,
    force: wgpu::Buffer,
    torque: wgpu::Buffer,
    history: [wgpu::Buffer; 2],
    wall_history: wgpu::Buffer,
    status: wgpu::Buffer,
    walls: wgpu::Buffer,
}

struct Kernels {
    bin: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    sort: wgpu::ComputePipeline,
    pairs: wgpu::ComputePipeline,
    walls: Option<wgpu::ComputePipeline>,
    integrate: wgpu::ComputePipeline,
}

/// The GPU side of a simulation (a bevy resource of a world built for the GPU backend).
#[derive(Resource)]
pub struct GpuState {
    gpu: GpuDevice,
    frame: FixedFrame,
    params: StepParams,
    buffers: Buffers,
    kernels: Kernels,
    /// Bind groups of even and odd steps (the history buffers swap roles).
    bind_groups: [wgpu::BindGroup; 2],
    parity: usize,
    encoder: Option<wgpu::CommandEncoder>,
    /// The open compute pass of `encoder`.
    pass: Option<wgpu::ComputePass<'static>>,
    pending: u32,
    walls: Vec<WallBlock>,
    parts: KernelParts,
    /// The readback buffer, kept between readbacks.
    staging: Option<wgpu::Buffer>,
    /// The last batch submitted.
    in_flight: Option<wgpu::SubmissionIndex>,
    /// Why the device stopped, if it did.
    lost: Option<String>,
}

/// The cell grid of a scene: origin and cells (fixed-point units).
struct Grid {
    origin: IVec3,
    cell: i32,
    dims: [u32; 3],
}

/// The box the particles and cylinder walls span, m.
fn scene_box(particles: &Particles, walls: &[Wall]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(Real::INFINITY);
    let mut hi = DVec3::splat(Real::NEG_INFINITY);
    for p in &particles.position {
        lo = lo.min(p.truncate() - p.w);
        hi = hi.max(p.truncate() + p.w);
    }
    for w in walls {
        if let WallShape::Cylinder {
            point,
            axis,
            radius,
        } = w.shape
        {
            // The cross-section's box; along the axis the particles' extent.
            let across = (DVec3::ONE - axis.abs()) * radius;
            let along_lo = lo.dot(axis.abs()) * axis.abs();
            let along_hi = hi.dot(axis.abs()) * axis.abs();
            let off = point - point.dot(axis.abs()) * axis.abs();
            lo = lo.min(off - across + along_lo);
            hi = hi.max(off + across + along_hi);
        }
    }
    (lo, hi)
}

impl Grid {
    fn new(frame: &FixedFrame, lo: DVec3, hi: DVec3, max_radius: Real) -> Self {
        let mut cell = (2.0 * max_radius / frame.unit).ceil().max(1.0);
        let lo = frame.to_fixed(lo) - IVec3::splat(cell as i32);
        let hi = frame.to_fixed(hi) + IVec3::splat(cell as i32);
        let extent = (hi - lo).as_dvec3();
        loop {
            let dims = (extent / cell).ceil().max(DVec3::ONE);
            if dims.x * dims.y * dims.z <= MAX_CELLS as f64 {
                return Self {
                    origin: lo,
                    cell: cell as i32,
                    dims: [dims.x as u32, dims.y as u32, dims.z as u32],
                };
            }
            cell *= 1.25;
        }
    }

    fn cells(&self) -> u32 {
        self.dims.iter().product()
    }
}

fn storage(device: &wgpu::Device, label: &str, contents: &[u8]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
    })
}

fn zeroed(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn vec4_f32(v: Vec4) -> [f32; 4] {
    v.as_vec4().to_array()
}

/// The particle arrays as the GPU holds them, in the CPU's slot order.
struct ParticleArrays {
    /// Centres in whole fixed-point units, and the id (w).
    positions: Vec<[i32; 4]>,
    /// The sub-unit rest of each centre, units.
    fractions: Vec<[f32; 4]>,
    /// Velocity and 1/mass.
    velocities: Vec<[f32; 4]>,
    /// Angular velocity and 1/moment of inertia.
    spins: Vec<[f32; 4]>,
    /// Radii in fixed-point units.
    radii: Vec<i32>,
}

impl ParticleArrays {
    fn of(frame: &FixedFrame, particles: &Particles) -> Self {
        let (positions, fractions) = particles
            .position
            .iter()
            .zip(&particles.id)
            .map(|(x, &id)| {
                let (whole, fraction) = frame.split(x.truncate());
                (
                    whole.extend(id as i32).to_array(),
                    fraction.as_vec3().extend(0.0).to_array(),
                )
            })
            .unzip();
        let f32s = |v: &[Vec4]| v.iter().map(|&x| vec4_f32(x)).collect();
        Self {
            positions,
            fractions,
            velocities: f32s(&particles.velocity),
            spins: f32s(&particles.angular_velocity),
            radii: particles
                .position
                .iter()
                .map(|x| frame.to_units(x.w))
                .collect(),
        }
    }
}

/// What a scene asks of the GPU backend.
pub struct GpuScene<'a> {
    /// The law as the GPU composes it.
    pub law: &'a GpuLaw,
    /// The initial particles.
    pub particles: &'a Particles,
    /// The walls.
    pub walls: &'a [Wall],
    /// Gravity, m/s².
    pub gravity: DVec3,
    /// Time step, s.
    pub dt: Real,
}

/// What a scene of `particles` spheres asks of the device (the history buffers are the
/// largest).
pub fn device_needs(particles: usize) -> DeviceNeeds {
    DeviceNeeds {
        storage_buffers: STORAGE_BUFFERS,
        largest_buffer: (particles as u64) * u64::from(HISTORY_SLOTS) * 16,
    }
}

impl GpuState {
    /// Uploads the scene and composes its kernels on an open device.
    pub fn new(gpu: GpuDevice, scene: &GpuScene) -> Result<Self, GpuError> {
        let p = scene.particles;
        let n = p.len();
        if scene.law.walls.len() != scene.walls.len() {
            return Err(GpuError::Unsupported(format!(
                "the law has materials for {} walls, the scene has {}",
                scene.law.walls.len(),
                scene.walls.len()
            )));
        }
        let (lo, hi) = scene_box(p, scene.walls);
        let centre = 0.5 * (lo + hi);
        let max_radius = p.position.iter().map(|x| x.w).fold(0.0, Real::max);
        // Room for the grid's margin of a cell and for spheres leaving the box a little.
        let frame = FixedFrame::new(centre, 0.5 * (hi - lo).max_element() + 4.0 * max_radius);
        let grid = Grid::new(&frame, lo, hi, max_radius);
        let cells = grid.cells();
        let parts = KernelParts::of(scene.law, scene.walls.len());
        let params = StepParams {
            grid_origin: grid.origin.extend(0).to_array(),
            grid_dims: [grid.dims[0], grid.dims[1], grid.dims[2], cells],
            gravity_dt: scene.gravity.as_vec3().extend(scene.dt as f32).to_array(),
            n: n as u32,
            cell_size: grid.cell,
            walls: scene.walls.len() as u32,
            slots: HISTORY_SLOTS,
            unit: frame.unit as f32,
            inv_unit: (1.0 / frame.unit) as f32,
            pad: [0; 2],
        };
        let gpu_device = &gpu.device;
        let arrays = ParticleArrays::of(&frame, p);
        let empty_history: Vec<[u32; 4]> = vec![[0, 0, 0, u32::MAX]; n * HISTORY_SLOTS as usize];
        let mut materials = vec![MaterialBlock::from(&scene.law.pair)];
        materials.extend(scene.law.walls.iter().map(MaterialBlock::from));
        let walls: Vec<WallBlock> = scene
            .walls
            .iter()
            .map(|w| WallBlock::new(w, &frame))
            .collect();
        let n4 = (n as u64) * 16;
        let buffers = Buffers {
            params: gpu_device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            }),
            pos: storage(gpu_device, "pos", bytemuck::cast_slice(&arrays.positions)),
            pos_frac: storage(
                gpu_device,
                "pos_frac",
                bytemuck::cast_slice(&arrays.fractions),
            ),
            vel: storage(gpu_device, "vel", bytemuck::cast_slice(&arrays.velocities)),
            omega: storage(gpu_device, "omega", bytemuck::cast_slice(&arrays.spins)),
            radius: storage(gpu_device, "radius", bytemuck::cast_slice(&arrays.radii)),
            force: zeroed(gpu_device, "force", n4),
            torque: zeroed(gpu_device, "torque", n4),
            history: [
                storage(
                    gpu_device,
                    "history 0",
                    bytemuck::cast_slice(&empty_history),
                ),
                storage(
                    gpu_device,
                    "history 1",
                    bytemuck::cast_slice(&empty_history),
                ),
            ],
            wall_history: zeroed(
                gpu_device,
                "wall_history",
                n as u64 * scene.walls.len() as u64 * 16,
            ),
            status: storage(
                gpu_device,
                "status",
                bytemuck::cast_slice(&[0u32, 0, 0, u32::MAX]),
            ),
            walls: storage(
                gpu_device,
                "walls",
                if walls.is_empty() {
                    &[0u8; std::mem::size_of::<WallBlock>()]
                } else {
                    bytemuck::cast_slice(&walls)
                },
            ),
        };
        let cell_of = zeroed(gpu_device, "cell_of", n as u64 * 4);
        let cell_count = zeroed(gpu_device, "cell_count", u64::from(cells) * 4);
        let cell_start = zeroed(gpu_device, "cell_start", u64::from(cells) * 4);
        let cell_end = zeroed(gpu_device, "cell_end", u64::from(cells) * 4);
        let sorted = zeroed(gpu_device, "sorted", n as u64 * 4);
        let material_buffer = storage(gpu_device, "materials", bytemuck::cast_slice(&materials));

        let source = compose(scene.law.source, parts);
        let module = crate::pipelines::module(gpu_device, &source)?;
        let layout = crate::pipelines::bind_group_layout(gpu_device);
        let pipeline =
            |entry: &str| crate::pipelines::pipeline(gpu_device, &layout, &module, entry);
        let kernels = Kernels {
            bin: pipeline("bin_particles")?,
            scan: pipeline("scan_cells")?,
            scatter: pipeline("scatter_particles")?,
            sort: pipeline("sort_cells")?,
            pairs: pipeline("pair_forces")?,
            walls: if parts.walls {
                Some(pipeline("wall_forces")?)
            } else {
                None
            },
            integrate: pipeline("integrate")?,
        };
        let group = |old: &wgpu::Buffer, new: &wgpu::Buffer| {
            let all: [&wgpu::Buffer; 19] = [
                &buffers.params,
                &buffers.pos,
                &buffers.vel,
                &buffers.omega,
                &buffers.radius,
                &buffers.force,
                &buffers.torque,
                &cell_of,
                &cell_count,
                &cell_start,
                &cell_end,
                &sorted,
                old,
                new,
                &buffers.wall_history,
                &buffers.status,
                &material_buffer,
                &buffers.walls,
                &buffers.pos_frac,
            ];
            let entries: Vec<wgpu::BindGroupEntry> = all
                .iter()
                .enumerate()
                .map(|(k, b)| wgpu::BindGroupEntry {
                    binding: k as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            gpu_device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("step"),
                layout: &layout,
                entries: &entries,
            })
        };
        let bind_groups = [
            group(&buffers.history[0], &buffers.history[1]),
            group(&buffers.history[1], &buffers.history[0]),
        ];
        Ok(Self {
            gpu,
            frame,
            params,
            buffers,
            kernels,
            bind_groups,
            parity: 0,
            encoder: None,
            pass: None,
            pending: 0,
            walls,
            parts,
            staging: None,
            in_flight: None,
            lost: None,
        })
    }

    /// Replaces the GPU's particles and histories (a restored checkpoint): `particles` in the
    /// CPU's slot order, `history` [`HISTORY_SLOTS`] rows per slot (δs as f32 bits, partner id;
    /// `u32::MAX` ends a row), `wall_history` one δs (m) per slot and wall.
    pub fn upload_state(
        &mut self,
        particles: &Particles,
        history: &[[u32; 4]],
        wall_history: &[[f32; 4]],
    ) {
        self.submit();
        let a = ParticleArrays::of(&self.frame, particles);
        let b = &self.buffers;
        let queue = &self.gpu.queue;
        queue.write_buffer(&b.pos, 0, bytemuck::cast_slice(&a.positions));
        queue.write_buffer(&b.pos_frac, 0, bytemuck::cast_slice(&a.fractions));
        queue.write_buffer(&b.vel, 0, bytemuck::cast_slice(&a.velocities));
        queue.write_buffer(&b.omega, 0, bytemuck::cast_slice(&a.spins));
        queue.write_buffer(&b.radius, 0, bytemuck::cast_slice(&a.radii));
        queue.write_buffer(&b.history[self.parity], 0, bytemuck::cast_slice(history));
        if !wall_history.is_empty() {
            queue.write_buffer(&b.wall_history, 0, bytemuck::cast_slice(wall_history));
        }
    }

    /// The contact histories after the last step: [`HISTORY_SLOTS`] rows per slot and one
    /// vector per slot and wall (see [`GpuState::upload_state`]).
    pub fn download_history(&mut self) -> (Vec<[u32; 4]>, Vec<[f32; 4]>) {
        self.submit();
        let current = self.buffers.history[self.parity].clone();
        let walls = self.buffers.wall_history.clone();
        // One readback for both.
        let mut words = self.read::<[u32; 4]>(&[&current, &walls]);
        let walls = if self.params.walls > 0 {
            bytemuck::cast_vec(words.pop().expect("wall history"))
        } else {
            Vec::new()
        };
        (words.remove(0), walls)
    }

    /// The composed kernel's optional parts.
    pub fn parts(&self) -> KernelParts {
        self.parts
    }

    fn dispatch(&mut self, which: fn(&Kernels) -> &wgpu::ComputePipeline, count: u32) {
        if self.pass.is_none() {
            let encoder = self.encoder.get_or_insert_with(|| {
                self.gpu
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("steps"),
                    })
            });
            // One compute pass per batch of steps: every dispatch is its own usage scope, so
            // wgpu still orders them.
            self.pass = Some(
                encoder
                    .begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: Some("steps"),
                        timestamp_writes: None,
                    })
                    .forget_lifetime(),
            );
        }
        let pass = self.pass.as_mut().expect("an open pass");
        pass.set_pipeline(which(&self.kernels));
        pass.set_bind_group(0, &self.bind_groups[self.parity], &[]);
        pass.dispatch_workgroups(count.div_ceil(WORKGROUP).max(1), 1, 1);
    }

    /// Encodes the broadphase: binning and the deterministic sort into cell order.
    pub fn encode_broadphase(&mut self) {
        let (n, cells) = (self.params.n, self.params.grid_dims[3]);
        self.dispatch(|k| &k.bin, n);
        // One workgroup of 256 invocations.
        self.dispatch(|k| &k.scan, 1);
        self.dispatch(|k| &k.scatter, n);
        self.dispatch(|k| &k.sort, cells);
    }

    /// Encodes the particle–particle contact forces.
    pub fn encode_pair_forces(&mut self) {
        self.dispatch(|k| &k.pairs, self.params.n);
    }

    /// Encodes the wall forces, first uploading the walls if they moved or changed speed.
    pub fn encode_wall_forces(&mut self, walls: &[Wall]) {
        let blocks: Vec<WallBlock> = walls
            .iter()
            .map(|w| WallBlock::new(w, &self.frame))
            .collect();
        if blocks != self.walls {
            // A write lands before the next submission: submit the steps encoded so far first.
            self.submit();
            self.gpu
                .queue
                .write_buffer(&self.buffers.walls, 0, bytemuck::cast_slice(&blocks));
            self.walls = blocks;
        }
        if self.kernels.walls.is_some() {
            self.dispatch(|k| k.walls.as_ref().expect("wall kernel"), self.params.n);
        }
    }

    /// Encodes the integration and ends the step; submits every [`BATCH_STEPS`] steps.
    pub fn encode_integrate(&mut self, dt: Real) {
        if self.params.gravity_dt[3] != dt as f32 {
            self.submit();
            self.params.gravity_dt[3] = dt as f32;
            self.gpu
                .queue
                .write_buffer(&self.buffers.params, 0, bytemuck::bytes_of(&self.params));
        }
        self.dispatch(|k| &k.integrate, self.params.n);
        self.parity ^= 1;
        self.pending += 1;
        if self.pending >= BATCH_STEPS {
            self.submit();
        }
    }

    /// Submits the steps encoded so far.
    pub fn submit(&mut self) {
        // The pass must end before its encoder finishes.
        self.pass = None;
        if let Some(encoder) = self.encoder.take() {
            // At most two batches in flight: waiting for the one before frees what it held.
            if let Some(previous) = self.in_flight.take()
                && let Err(e) = self.gpu.device.poll(wgpu::PollType::Wait {
                    submission_index: Some(previous),
                    timeout: None,
                })
                && self.lost.is_none()
            {
                self.lost = Some(e.to_string());
            }
            self.in_flight = Some(self.gpu.queue.submit([encoder.finish()]));
        }
        self.pending = 0;
    }

    /// Copies `buffers` into the staging buffer (kept between readbacks, grown when needed),
    /// waits for the GPU and returns their contents.
    fn read<T: Pod>(&mut self, buffers: &[&wgpu::Buffer]) -> Vec<Vec<T>> {
        let device = &self.gpu.device;
        let offsets: Vec<u64> = buffers
            .iter()
            .scan(0u64, |at, b| {
                let start = *at;
                *at += b.size().next_multiple_of(256);
                Some(start)
            })
            .collect();
        let total: u64 = buffers.iter().map(|b| b.size().next_multiple_of(256)).sum();
        if self.staging.as_ref().is_none_or(|s| s.size() < total) {
            self.staging = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("staging"),
                size: total,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        let staging = self.staging.as_ref().expect("staging buffer");
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
        for (b, &at) in buffers.iter().zip(&offsets) {
            encoder.copy_buffer_to_buffer(b, 0, staging, at, b.size());
        }
        self.gpu.queue.submit([encoder.finish()]);
        let slice = staging.slice(..total);
        slice.map_async(wgpu::MapMode::Read, |r| {
            r.expect("mapping the staging buffer for reading");
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .expect("waiting for the GPU");
        let data = {
            let view = slice.get_mapped_range().expect("a mapped staging buffer");
            buffers
                .iter()
                .zip(&offsets)
                .map(|(b, &at)| {
                    let range = at as usize..(at + b.size()) as usize;
                    bytemuck::cast_slice::<u8, T>(&view[range]).to_vec()
                })
                .collect()
        };
        staging.unmap();
        data
    }

    /// Waits for the encoded steps and copies the particles and their loads into the CPU's
    /// mirror (slot order is the GPU's, which never re-sorts). An error reports what the GPU
    /// flagged: a particle with more contacts than history slots, or non-finite velocities.
    pub fn download(&mut self, particles: &mut Particles, loads: &mut Loads) -> Result<(), String> {
        self.submit();
        let b = &self.buffers;
        let sources = [
            &b.pos,
            &b.pos_frac,
            &b.vel,
            &b.omega,
            &b.force,
            &b.torque,
            &b.status,
        ]
        .map(Clone::clone);
        let mut words = self.read::<[u32; 4]>(&sources.each_ref());
        let status = words.pop().expect("status")[0];
        let ints: Vec<[i32; 4]> = bytemuck::cast_vec(words.remove(0));
        let floats: Vec<Vec<[f32; 4]>> = words.into_iter().map(bytemuck::cast_vec).collect();
        let n = particles.len();
        let to64 = |v: &[f32; 4], w: Real| Vec4::new(v[0].into(), v[1].into(), v[2].into(), w);
        for s in 0..n {
            let q = IVec3::new(ints[s][0], ints[s][1], ints[s][2]);
            let r = particles.position[s].w;
            let fraction = to64(&floats[0][s], 0.0).truncate();
            particles.position[s] = self.frame.to_metres_with(q, fraction).extend(r);
            let inv_mass = particles.velocity[s].w;
            particles.velocity[s] = to64(&floats[1][s], inv_mass);
            let inv_inertia = particles.angular_velocity[s].w;
            particles.angular_velocity[s] = to64(&floats[2][s], inv_inertia);
        }
        loads.force = floats[3][..n].iter().map(|f| to64(f, 0.0)).collect();
        loads.torque = floats[4][..n]
            .iter()
            .map(|t| to64(t, t[3].into()))
            .collect();
        if let Some(e) = &self.lost {
            return Err(format!("the GPU stopped: {e}"));
        }
        if status[0] > HISTORY_SLOTS {
            return Err(format!(
                "particle {} has {} contacts, more than the GPU's {HISTORY_SLOTS} history slots \
                 per particle (an overlap far beyond what the time step allows, or spheres much \
                 smaller than their neighbours)",
                status[1], status[0]
            ));
        }
        if status[2] > 0 {
            return Err(format!(
                "{} particles have non-finite velocities (the first, id {}): the time step is \
                 too large for the contact stiffness, or the spheres started overlapping",
                status[2], status[3]
            ));
        }
        Ok(())
    }
}
