//! Finding a GPU: the adapter, the device with the limits a scene needs, and what to report.

use serde::{Deserialize, Serialize};

/// Set to `1` to make a missing adapter an error in the GPU tests instead of a skip (CI).
pub const REQUIRE_GPU_VAR: &str = "SCREE_REQUIRE_GPU";

/// Why the GPU backend cannot run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter was found.
    #[error(
        "no GPU adapter found (wgpu tried Vulkan, Metal and DX12; on Linux without a GPU, Mesa's \
         lavapipe gives one: `apt-get install mesa-vulkan-drivers libvulkan1`): {0}"
    )]
    NoAdapter(String),
    /// The adapter lacks a limit the scene needs.
    #[error("the GPU {adapter} allows {limit} = {has}, the scene needs {needs}")]
    Limit {
        /// The adapter's name.
        adapter: String,
        /// The wgpu limit's name.
        limit: &'static str,
        /// What the adapter allows.
        has: u64,
        /// What the scene needs.
        needs: u64,
    },
    /// The device could not be created.
    #[error("the GPU {adapter} refused a device: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// The law or the scene has a part the GPU backend does not run.
    #[error("{0}")]
    Unsupported(String),
}

/// The adapter a run used, as logged and written to `summary.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AdapterDescription {
    /// The adapter's name (e.g. "NVIDIA H100 80GB HBM3", "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub name: String,
    /// The graphics API wgpu drives it through (Vulkan, Metal, Dx12).
    pub backend: String,
    /// The driver's name and version.
    pub driver: String,
    /// Discrete, integrated, virtual or CPU (a software rasteriser such as lavapipe).
    pub device_type: String,
}

impl AdapterDescription {
    fn of(info: &wgpu::AdapterInfo) -> Self {
        Self {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_string(),
            device_type: format!("{:?}", info.device_type),
        }
    }

    /// True for a software adapter (no GPU hardware).
    pub fn is_software(&self) -> bool {
        self.device_type == "Cpu"
    }
}

/// What a scene needs of the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeviceNeeds {
    /// Storage buffers bound to the compute stage at once.
    pub storage_buffers: u32,
    /// The largest storage buffer, bytes.
    pub largest_buffer: u64,
}

/// An open device and its queue.
pub struct GpuDevice {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What it is.
    pub adapter: AdapterDescription,
}

/// The first adapter wgpu offers, high performance preferred.
pub fn find_adapter() -> Result<wgpu::Adapter, GpuError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        ..Default::default()
    }))
    .map_err(|e| GpuError::NoAdapter(e.to_string()))
}

impl GpuDevice {
    /// Opens a device on the first adapter with the limits `needs` asks for.
    pub fn open(needs: DeviceNeeds) -> Result<Self, GpuError> {
        let adapter = find_adapter()?;
        let description = AdapterDescription::of(&adapter.get_info());
        let has = adapter.limits();
        let mut limits = wgpu::Limits::default();
        let check = |limit: &'static str, has: u64, needs: u64| {
            if has < needs {
                Err(GpuError::Limit {
                    adapter: description.name.clone(),
                    limit,
                    has,
                    needs,
                })
            } else {
                Ok(())
            }
        };
        check(
            "max_storage_buffers_per_shader_stage",
            has.max_storage_buffers_per_shader_stage.into(),
            needs.storage_buffers.into(),
        )?;
        check(
            "max_storage_buffer_binding_size",
            has.max_storage_buffer_binding_size,
            needs.largest_buffer,
        )?;
        check("max_buffer_size", has.max_buffer_size, needs.largest_buffer)?;
        limits.max_storage_buffers_per_shader_stage = needs.storage_buffers;
        limits.max_storage_buffer_binding_size = limits
            .max_storage_buffer_binding_size
            .max(needs.largest_buffer);
        limits.max_buffer_size = limits.max_buffer_size.max(needs.largest_buffer);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("scree"),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device {
            adapter: description.name.clone(),
            message: e.to_string(),
        })?;
        tracing::info!(
            "GPU: {} ({}, {}, {})",
            description.name,
            description.backend,
            description.device_type,
            description.driver
        );
        Ok(Self {
            device,
            queue,
            adapter: description,
        })
    }
}

/// True when the environment asks the GPU tests to fail without an adapter ([`REQUIRE_GPU_VAR`]).
pub fn gpu_required() -> bool {
    std::env::var(REQUIRE_GPU_VAR).is_ok_and(|v| v == "1")
}
