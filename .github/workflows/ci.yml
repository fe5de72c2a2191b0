name: CI
on:
  push:
    branches: [main]
  pull_request:

jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95"
          components: rustfmt, clippy
      - uses: Swatinem/rust-cache@v2
      # The Python step of .ci/run makes its own venv from this interpreter.
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      # The same steps as .ci/run, which is what the project's own CI runs.
      - run: bash .ci/run
