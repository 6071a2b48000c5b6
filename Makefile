# Entry points. Each target calls cargo or the hrc binary; no pipeline logic lives here.
CARGO ?= cargo
# `make train QUICK=1` runs the short training of pipelines/quick.toml.
PIPELINE ?= $(if $(QUICK),pipelines/quick.toml,pipelines/default.toml)
TARGET_DIR = $(or $(CARGO_TARGET_DIR),target)
# Built together with the tests, so `make train` after `make test` reuses that build: a plain
# `cargo run` resolves features without the dev-dependencies and would rebuild polars.
HRC = $(TARGET_DIR)/debug/hrc
# Clippy lints run inside the one build (clippy-driver wraps rustc for this crate only), so the
# dependencies compile once rather than once for `cargo clippy` and again for the tests. Every
# target that builds uses the same environment, so none of them rebuilds what another built.
export RUSTC_WORKSPACE_WRAPPER = clippy-driver
export CLIPPY_ARGS = -D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__

.PHONY: deps test test-heavy train report bench bench-twin fmt

## Install the system packages the build needs (idempotent).
deps:
	@scripts/install-deps.sh

## Format check, lints, then every test (unit, integration, doc). The wgpu backend's
## type-check (8 min cold) is in the heavy tier, run before a change to the network or the
## devices is called done.
test: deps
	$(CARGO) fmt --check
	$(CARGO) build --all-targets
	@if $(CARGO) nextest --version >/dev/null 2>&1; then \
		$(CARGO) nextest run --no-fail-fast && $(CARGO) test --doc; \
	else \
		$(CARGO) test --no-fail-fast; \
	fi

## The heavy tier: the wgpu backend type-checked and linted, the remote store against a local
## S3 server (moto), the Python and Java clients, a 4-shard team study on a single-node Slurm
## cluster, the Kubernetes manifests against the API schemas. Installs what it needs (Debian
## packages, a Python venv; root); run it before calling scale-out, network or device work done.
test-heavy: deps
	scripts/test-heavy.sh

## The whole pipeline on the shipped sample data; each stage is skipped when up to date.
train: deps
	$(CARGO) build --quiet --tests --bins
	$(HRC) run --pipeline $(PIPELINE)

## The report of the trained pipeline (after `make train`): trains the two ablation policies
## and runs the team study when they are missing, then writes models/reports/<id>/report.md.
report: deps
	$(CARGO) build --quiet --tests --bins
	$(HRC) report --pipeline $(PIPELINE)

## Criterion benchmarks (release profile; plain rustc, since clippy-driver turns MIR
## optimizations off); figures go in BENCHMARKS.md.
bench: deps
	env -u RUSTC_WORKSPACE_WRAPPER -u CLIPPY_ARGS $(CARGO) bench

## hrc's policy benches beside the PyTorch twin (benches/twin) on the same exported batch,
## back to back, 2 threads each; prints the ratios. Needs `pip install -r benches/twin/requirements.txt`.
bench-twin: deps
	scripts/bench-twin.sh

fmt:
	$(CARGO) fmt
