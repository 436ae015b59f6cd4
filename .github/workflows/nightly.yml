# Nightly regression: reference suite in every parallel mode, compared with the committed
# baselines (tests/baselines/), plus the slow tests; report and recordings as artifacts.
name: nightly
on:
  schedule:
    - cron: "30 2 * * *"
  workflow_dispatch: {}
jobs:
  nightly:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0        # git describe in the provenance columns
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: install from the lock file
        run: python -m venv .venv && .venv/bin/pip install -e ".[test,dask]" -c constraints.txt
      - name: slow tests
        run: .venv/bin/python -m pytest -m slow
      - name: reference suite and regression
        run: .venv/bin/python -m pipeline nightly --output-dir outputs/nightly
      - name: upload report, drift tables and recordings
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: nightly-${{ github.run_id }}
          path: |
            outputs/nightly/*/regress/
            outputs/nightly/loky/report/
            outputs/nightly/loky/recordings/
          if-no-files-found: warn
  install-py313:
    # The wheel installs on Python 3.13 (outside the checkout) and runs one case from an
    # empty folder (tests/pipeline/test_install.py); the default suite passes there too.
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0
      - uses: actions/setup-python@v5
        with:
          python-version: "3.13"
      - name: install from the lock file on 3.13
        run: python -m venv .venv && .venv/bin/pip install -e ".[test]" -c constraints.txt
      - name: wheel into a fresh 3.13 venv, one case from an empty folder
        run: .venv/bin/python -m pytest -m slow tests/pipeline/test_install.py
      - name: default suite on 3.13
        run: .venv/bin/python -m pytest
