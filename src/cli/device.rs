//! Picks the burn device once, at the entry point: `--device`, else `BURN_DEVICE`, else the CPU.

use burn::prelude::Device;

/// The device named `name` (`cpu`/`flex`, or `wgpu` / `cuda` in a build with that feature).
pub fn pick(name: Option<&str>) -> anyhow::Result<Device> {
    let env = std::env::var("BURN_DEVICE").ok();
    let name = name.or(env.as_deref()).unwrap_or("cpu");
    match name.trim().to_ascii_lowercase().as_str() {
        "cpu" | "flex" => Ok(Device::flex()),
        #[cfg(feature = "cuda")]
        "cuda" => Ok(Device::cuda(0)),
        #[cfg(feature = "wgpu")]
        "wgpu" => Ok(Device::wgpu(Default::default())),
        #[cfg(not(feature = "cuda"))]
        "cuda" => anyhow::bail!(
            "device `cuda` needs a build with its backend: cargo build --release --features cuda \
             (its build downloads LLVM, so it needs internet access)"
        ),
        #[cfg(not(feature = "wgpu"))]
        "wgpu" => anyhow::bail!(
            "device `wgpu` needs a build with its backend: cargo build --release --features wgpu"
        ),
        other => anyhow::bail!("unknown device `{other}`: expected cpu, cuda or wgpu"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_checked() {
        assert!(pick(Some("cpu")).is_ok());
        assert!(pick(Some("tpu"))
            .unwrap_err()
            .to_string()
            .contains("unknown device"));
    }
}
