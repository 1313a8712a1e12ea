//! The GPU kernels' contract, checked on the CPU with naga (no adapter needed): every composed
//! kernel of every registered law that has WGSL parses and validates, in every combination of
//! the optional parts, and every struct the host shares with WGSL has naga's size and offsets.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use scree_contact::{ContactLaw, WallMaterials, registered_keys, registered_laws};
use scree_gpu::layout::{MaterialBlock, StepParams, WallBlock};
use scree_gpu::{KernelParts, compose};
use scree_plugins as _;

/// Parses and validates a composed module; panics with naga's message.
fn validated(source: &str, what: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(source)));
    Validator::new(ValidationFlags::all(), Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{what}: {}", e.emit_to_string(source)));
    module
}

/// The GPU form of the law `name` built from its `[contact]` table `example`.
fn gpu_law(name: &str, example: &str) -> Result<scree_contact::gpu::GpuLaw, String> {
    let contact: Box<dyn ContactLaw> = toml::from_str(example)
        .unwrap_or_else(|e| panic!("{name}: its example does not parse: {e}"));
    let materials =
        WallMaterials::collect(registered_keys(name), std::iter::empty()).expect("no walls");
    contact.build(&materials).expect("the example builds").gpu()
}

fn every_part_combination() -> Vec<KernelParts> {
    (0..8)
        .map(|bits| KernelParts {
            tangential: bits & 1 != 0,
            rolling: bits & 2 != 0,
            walls: bits & 4 != 0,
        })
        .collect()
}

#[test]
fn every_composed_kernel_of_every_law_with_wgsl_validates() {
    let mut with_wgsl = 0;
    for law in registered_laws() {
        match gpu_law(law.name, law.example) {
            Ok(gpu) => {
                with_wgsl += 1;
                for parts in every_part_combination() {
                    validated(
                        &compose(gpu.source, parts),
                        &format!("{} with {:?}", law.name, parts.defines()),
                    );
                }
            }
            Err(e) => assert!(e.contains("has no WGSL"), "{}: {e}", law.name),
        }
    }
    assert!(with_wgsl >= 2, "the Zhou and linear laws run on the GPU");
}

/// naga's size of the struct `name` and its members' offsets.
fn naga_layout(module: &naga::Module, name: &str) -> (u32, Vec<u32>) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    (
        layouter[handle].size,
        members.iter().map(|m| m.offset).collect(),
    )
}

#[test]
fn host_structs_have_the_wgsl_layout() {
    let law = registered_laws()
        .into_iter()
        .find(|l| l.name == "zhou_hertz_mindlin")
        .expect("the Zhou law is registered");
    let gpu = gpu_law(law.name, law.example).expect("the Zhou law has WGSL");
    let all = KernelParts {
        tangential: true,
        rolling: true,
        walls: true,
    };
    let module = validated(&compose(gpu.source, all), "zhou");
    use std::mem::{offset_of, size_of};
    let params = [
        offset_of!(StepParams, grid_origin),
        offset_of!(StepParams, grid_dims),
        offset_of!(StepParams, gravity_dt),
        offset_of!(StepParams, n),
        offset_of!(StepParams, cell_size),
        offset_of!(StepParams, walls),
        offset_of!(StepParams, slots),
        offset_of!(StepParams, unit),
        offset_of!(StepParams, inv_unit),
        offset_of!(StepParams, pad),
        offset_of!(StepParams, pad) + 4,
    ];
    let as_u32 = |v: &[usize]| v.iter().map(|&o| o as u32).collect::<Vec<_>>();
    assert_eq!(
        naga_layout(&module, "Params"),
        (size_of::<StepParams>() as u32, as_u32(&params))
    );
    assert_eq!(
        naga_layout(&module, "Material"),
        (
            size_of::<MaterialBlock>() as u32,
            as_u32(&[
                offset_of!(MaterialBlock, law),
                offset_of!(MaterialBlock, rolling)
            ])
        )
    );
    assert_eq!(
        naga_layout(&module, "Wall"),
        (
            size_of::<WallBlock>() as u32,
            as_u32(&[
                offset_of!(WallBlock, point),
                offset_of!(WallBlock, center),
                offset_of!(WallBlock, axis),
                offset_of!(WallBlock, dir),
                offset_of!(WallBlock, velocity),
                offset_of!(WallBlock, angular_velocity),
            ])
        )
    );
}
