# Entry points. Each target calls cargo or the hrc binary; no pipeline logic lives here.
CARGO ?= cargo
# `make train QUICK=1` runs the short training of pipelines/quick.toml.
PIPELINE ?= $(if $(QUICK),pipelines/quick.toml,pipelines/default.toml)
TARGET_DIR = $(or $(CARGO_TARGET_DIR),target)
# Built together with the tests, so `make train` after `make test` reuses that build: a plain
# `cargo run` resolves features without the dev-dependencies and would rebuild polars.
HRC = $(TARGET_DIR)/debug/hrc

.PHONY: deps test train bench fmt

## Install the system packages the build needs (idempotent).
deps:
	@scripts/install-deps.sh

## Format check, lints, then every test (unit, integration, doc).
test: deps
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings
	@if $(CARGO) nextest --version >/dev/null 2>&1; then \
		$(CARGO) nextest run --no-fail-fast && $(CARGO) test --doc; \
	else \
		$(CARGO) test --no-fail-fast; \
	fi

## The whole pipeline on the shipped sample data; each stage is skipped when up to date.
train: deps
	$(CARGO) build --quiet --tests --bins
	$(HRC) run --pipeline $(PIPELINE)

## Criterion benchmarks (release profile); figures go in BENCHMARKS.md.
bench: deps
	$(CARGO) bench

fmt:
	$(CARGO) fmt
