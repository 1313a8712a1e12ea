//! Which backend a simulation steps on: the run flag `--backend`, the law, the scene and the
//! adapters found decide.

use scree_broadphase::PeriodicBox;
use scree_config::Backend;
use scree_contact::InstalledLaw;
use scree_contact::gpu::GpuLaw;
use scree_core::{ConfigError, ConfigResult};
use scree_gpu::{AdapterDescription, GpuDevice, device_needs};
use scree_walls::GluedParticles;

/// The backend a simulation runs on, as reported in `summary.json`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct BackendReport {
    /// `cpu` or `gpu`.
    pub backend: String,
    /// The GPU adapter, for `gpu`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adapter: Option<AdapterDescription>,
}

impl BackendReport {
    /// The CPU backend.
    pub fn cpu() -> Self {
        Self {
            backend: "cpu".into(),
            adapter: None,
        }
    }

    /// Whether the steps run on a GPU.
    pub fn is_gpu(&self) -> bool {
        self.adapter.is_some()
    }

    /// The GPU backend on `adapter`.
    pub fn gpu(adapter: AdapterDescription) -> Self {
        Self {
            backend: "gpu".into(),
            adapter: Some(adapter),
        }
    }
}

/// What the scene needs that the GPU backend does not run, if anything.
fn gpu_unsupported(
    law: &dyn InstalledLaw,
    periodic: &PeriodicBox,
    glued: &GluedParticles,
) -> Result<GpuLaw, String> {
    if *periodic != PeriodicBox::default() {
        return Err("the GPU backend has no periodic boundaries yet".into());
    }
    if !glued.is_empty() {
        return Err("the GPU backend has no particles glued to walls yet".into());
    }
    law.gpu()
}

fn refused(message: String) -> ConfigError {
    ConfigError::Invalid {
        key: "--backend".into(),
        message,
    }
}

/// The device and law to run on the GPU, or `None` for the CPU, as `flag` asks: `gpu` refuses
/// what the GPU cannot run with an error naming it; `auto` falls back to the CPU (logged) when
/// there is no hardware adapter or the scene needs what the GPU lacks.
pub fn choose(
    flag: Backend,
    law: &dyn InstalledLaw,
    periodic: &PeriodicBox,
    glued: &GluedParticles,
    particles: usize,
) -> ConfigResult<Option<(GpuDevice, GpuLaw)>> {
    let fallback = |why: String| {
        tracing::info!("backend auto: running on the CPU ({why})");
        Ok(None)
    };
    match flag {
        Backend::Cpu => Ok(None),
        Backend::Gpu => {
            let law = gpu_unsupported(law, periodic, glued)
                .map_err(|e| refused(format!("this scene cannot run on the GPU: {e}")))?;
            let device =
                GpuDevice::open(device_needs(particles)).map_err(|e| refused(e.to_string()))?;
            Ok(Some((device, law)))
        }
        Backend::Auto => {
            let law = match gpu_unsupported(law, periodic, glued) {
                Ok(law) => law,
                Err(e) => return fallback(e),
            };
            match GpuDevice::open(device_needs(particles)) {
                Ok(device) if device.adapter.is_software() => fallback(format!(
                    "the only adapter, {}, is a software one",
                    device.adapter.name
                )),
                Ok(device) => Ok(Some((device, law))),
                Err(e) => fallback(e.to_string()),
            }
        }
    }
}
