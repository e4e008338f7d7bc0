# Example GitHub Actions workflow: copy to .github/workflows/ of a repository that keeps
# ROSCO DISCON.IN files (and optionally their fowt-tune case files).
# Every finding becomes an annotation on the offending DISCON.IN line (--format github);
# the job fails (exit 1) on errors: an unstable closed loop, platform damping more than
# 0.02 below the declared target, a sign ROSCO would misread, a file ROSCO would reject.
# Add --strict to fail on warnings too, --allow CODE to accept a known finding.
name: fowt-tune check
on:
  pull_request:
    paths: ["**/*.IN", "**/case*.yaml"]
  push:
    branches: [main]
jobs:
  check:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
        with:
          fetch-depth: 0            # --changed compares with the base branch
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - run: pip install fowt-tune   # or: pip install "git+https://github.com/<owner>/fowt-tune"
      # the DISCON files changed by the pull request (all of them on a push)
      - name: check changed DISCON files
        if: github.event_name == 'pull_request'
        run: fowt-tune check --changed "origin/${{ github.base_ref }}" --format github
      - name: check all DISCON files
        if: github.event_name != 'pull_request'
        run: git ls-files '*.IN' | xargs --no-run-if-empty fowt-tune check --format github
      # a tuning's closed loop on its case (same verdict as `fowt-tune schedule`)
      # - run: fowt-tune check tunings/DISCON.IN --case tunings/case.yaml --format github
