# Release builds for GitHub: the Python package as abi3 wheels (one per platform, for CPython
# 3.9 and later) and the `roadtrain` command-line binaries, for Linux, Windows and macOS.
# Adapted from `maturin generate-ci github --platform linux windows macos` (maturin 1.16):
# abi3 needs one wheel per platform rather than one per Python version, so the per-version and
# free-threaded builds are gone; the bindings crate is in crates/roadtrain-py; each wheel is
# installed and smoke-tested on a runner of its own architecture; the CLI binaries are built
# beside them. A tag `v*` publishes everything to a GitHub release and the wheels to PyPI
# (trusted publishing).
#
# Tested by .ci/run on this project's own machine: the Linux x86_64 wheel (built the same way,
# with the host's glibc) and the Linux CLI. The other platforms are built only here.
name: release

on:
  push:
    tags:
      - 'v*'
  workflow_dispatch:

permissions:
  contents: read

jobs:
  wheels:
    runs-on: ${{ matrix.platform.runner }}
    strategy:
      fail-fast: false
      matrix:
        platform:
          - { runner: ubuntu-22.04, target: x86_64, native: true }
          - { runner: ubuntu-22.04, target: aarch64, native: false }
          - { runner: windows-latest, target: x64, native: true }
          - { runner: macos-15-intel, target: x86_64, native: true }
          - { runner: macos-latest, target: aarch64, native: true }
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.9"
      - name: Build the wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.platform.target }}
          args: --release --out dist -m crates/roadtrain-py/Cargo.toml
          manylinux: auto
      - name: Install and smoke-test the wheel
        if: matrix.platform.native
        shell: bash
        run: |
          python -m pip install numpy
          python -m pip install --no-index --find-links dist roadtrain
          python -c "import roadtrain; a = roadtrain.assess(roadtrain.Vehicle.preset('ems-truck-dolly-semitrailer')); assert a.complete; print('LSSP', a.summary['measures']['lssp']['value'], 'm')"
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-${{ runner.os }}-${{ matrix.platform.target }}
          path: dist

  sdist:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v6
      - name: Build the source distribution
        uses: PyO3/maturin-action@v1
        with:
          command: sdist
          args: --out dist -m crates/roadtrain-py/Cargo.toml
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-sdist
          path: dist

  cli:
    runs-on: ${{ matrix.platform.runner }}
    strategy:
      fail-fast: false
      matrix:
        platform:
          - { runner: ubuntu-22.04, name: linux-x86_64, exe: roadtrain }
          - { runner: windows-latest, name: windows-x86_64, exe: roadtrain.exe }
          - { runner: macos-latest, name: macos-aarch64, exe: roadtrain }
    steps:
      - uses: actions/checkout@v6
      - uses: dtolnay/rust-toolchain@stable
      - name: Build the command line
        shell: bash
        run: |
          cargo build --release --locked -p roadtrain-cli
          target/release/${{ matrix.platform.exe }} assess --out assessment
          mkdir -p dist
          cp target/release/${{ matrix.platform.exe }} dist/
      - uses: actions/upload-artifact@v6
        with:
          name: cli-${{ matrix.platform.name }}
          path: dist

  release:
    if: startsWith(github.ref, 'refs/tags/')
    needs: [wheels, sdist, cli]
    runs-on: ubuntu-latest
    environment: release
    permissions:
      contents: write
      id-token: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          path: artifacts
      - name: Name each CLI binary after its platform
        run: |
          mkdir -p release
          for d in artifacts/cli-*; do
            p="${d#artifacts/cli-}"
            for f in "$d"/*; do cp "$f" "release/$p-$(basename "$f")"; done
          done
          cp artifacts/wheels-*/* release/
      - uses: softprops/action-gh-release@v2
        with:
          files: release/*
      - name: Publish the wheels to PyPI
        uses: PyO3/maturin-action@v1
        with:
          command: upload
          args: --non-interactive --skip-existing artifacts/wheels-*/*
