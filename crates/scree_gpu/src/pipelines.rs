//! Shader module, bind group layout and compute pipelines of the composed kernel.

use crate::device::GpuError;
use crate::state::STORAGE_BUFFERS;

/// Compiles the composed WGSL, turning a validation error into [`GpuError`].
pub fn module(device: &wgpu::Device, source: &str) -> Result<wgpu::ShaderModule, GpuError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("scree step"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Unsupported(format!(
            "the composed contact kernel does not compile: {e}"
        ))),
        None => Ok(module),
    }
}

/// The one layout every kernel binds: the uniform, then the storage buffers of
/// `shaders/common.wgsl` in binding order.
pub fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let entries: Vec<wgpu::BindGroupLayoutEntry> =
        std::iter::once(entry(0, wgpu::BufferBindingType::Uniform))
            .chain(
                (1..=STORAGE_BUFFERS)
                    .map(|b| entry(b, wgpu::BufferBindingType::Storage { read_only: false })),
            )
            .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("step"),
        entries: &entries,
    })
}

/// The compute pipeline of `entry` in `module`.
pub fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> Result<wgpu::ComputePipeline, GpuError> {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(entry),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(&pipeline_layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(GpuError::Unsupported(format!(
            "the kernel {entry} cannot be built: {e}"
        ))),
        None => Ok(pipeline),
    }
}
