//! The contact kernel composed for one scene: the engine's shaders and the law's WGSL, with only
//! the parts the scene needs.
//!
//! Plain composition: the files are concatenated in a fixed order, and the lines between
//! `//#if NAME` and `//#endif` are kept only when the scene defines `NAME` (blocks may nest).
//! A scene without friction has no tangential history and no torques (`TANGENTIAL`), one
//! without rolling friction no rolling code (`ROLLING`), one without walls no wall kernel
//! (`WALLS`), and spins are integrated only when something makes torques (`ROTATION`).

use scree_contact::gpu::GpuLaw;

/// The engine's shaders (`shaders/` at the repository root), in composition order; the law's
/// WGSL goes between the first and the rest.
pub const ENGINE_SHADERS: [(&str, &str); 4] = [
    ("common.wgsl", include_str!("../../../shaders/common.wgsl")),
    (
        "broadphase.wgsl",
        include_str!("../../../shaders/broadphase.wgsl"),
    ),
    (
        "contact.wgsl",
        include_str!("../../../shaders/contact.wgsl"),
    ),
    (
        "integrate.wgsl",
        include_str!("../../../shaders/integrate.wgsl"),
    ),
];

/// The optional parts of the step a scene needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct KernelParts {
    /// Some contact has a tangential force (history, torques).
    pub tangential: bool,
    /// Some contact has spin-capped rolling resistance.
    pub rolling: bool,
    /// The scene has walls.
    pub walls: bool,
}

impl KernelParts {
    /// The parts of a scene with the law `law` and `walls` walls.
    pub fn of(law: &GpuLaw, walls: usize) -> Self {
        Self {
            tangential: law.tangential,
            rolling: law.rolling,
            walls: walls > 0,
        }
    }

    /// Spins are integrated: some contact makes a torque.
    pub fn rotation(&self) -> bool {
        self.tangential || self.rolling
    }

    /// The `//#if` names this scene defines.
    pub fn defines(&self) -> Vec<&'static str> {
        [
            (self.tangential, "TANGENTIAL"),
            (self.rolling, "ROLLING"),
            (self.walls, "WALLS"),
            (self.rotation(), "ROTATION"),
        ]
        .into_iter()
        .filter_map(|(on, name)| on.then_some(name))
        .collect()
    }
}

/// The WGSL module of a scene: the engine's shaders around the law's, with `parts`' blocks.
pub fn compose(law_source: &str, parts: KernelParts) -> String {
    let defines = parts.defines();
    let mut out = String::new();
    let (first, rest) = ENGINE_SHADERS.split_first().expect("engine shaders");
    let sources = std::iter::once(*first)
        .chain(std::iter::once(("law.wgsl", law_source)))
        .chain(rest.iter().copied());
    for (name, source) in sources {
        out.push_str(&format!("// ---- {name}\n"));
        out.push_str(&select_blocks(source, &defines));
    }
    out
}

/// The lines of `source` outside `//#if NAME` … `//#endif` blocks whose name is not defined.
fn select_blocks(source: &str, defines: &[&str]) -> String {
    let mut kept = String::new();
    // Each open block: whether its lines are kept.
    let mut open: Vec<bool> = Vec::new();
    for line in source.lines() {
        let directive = line.trim_start();
        if let Some(name) = directive.strip_prefix("//#if ") {
            let outer = open.last().copied().unwrap_or(true);
            open.push(outer && defines.contains(&name.trim()));
        } else if directive.starts_with("//#endif") {
            open.pop();
        } else if open.last().copied().unwrap_or(true) {
            kept.push_str(line);
            kept.push('\n');
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_kept_only_when_defined_and_nest() {
        let source = "a\n//#if X\nb\n//#if Y\nc\n//#endif\nd\n//#endif\ne\n";
        assert_eq!(select_blocks(source, &[]), "a\ne\n");
        assert_eq!(select_blocks(source, &["X"]), "a\nb\nd\ne\n");
        assert_eq!(select_blocks(source, &["Y"]), "a\ne\n");
        assert_eq!(select_blocks(source, &["X", "Y"]), "a\nb\nc\nd\ne\n");
    }

    #[test]
    fn the_engine_shaders_balance_their_blocks() {
        for (name, source) in ENGINE_SHADERS {
            let opened = source.matches("//#if ").count();
            let closed = source.matches("//#endif").count();
            assert_eq!(opened, closed, "{name}");
        }
    }
}
