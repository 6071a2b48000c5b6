//! Picks the burn device once, at the entry point: `--device`, else `BURN_DEVICE`, else the CPU.

use burn::prelude::Device;

/// The device named `name` (`cpu`/`flex`, or `cuda`/`wgpu` in a build with the `gpu` feature).
pub fn pick(name: Option<&str>) -> anyhow::Result<Device> {
    let env = std::env::var("BURN_DEVICE").ok();
    let name = name.or(env.as_deref()).unwrap_or("cpu");
    match name.trim().to_ascii_lowercase().as_str() {
        "cpu" | "flex" => Ok(Device::flex()),
        #[cfg(feature = "gpu")]
        "cuda" => Ok(Device::cuda(0)),
        #[cfg(feature = "gpu")]
        "wgpu" => Ok(Device::wgpu(Default::default())),
        "cuda" | "wgpu" => anyhow::bail!(
            "device `{name}` needs a build with the GPU backends: cargo build --release --features gpu"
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
