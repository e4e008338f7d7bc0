# pre-commit hook of fowt-tune (https://pre-commit.com): check DISCON.IN files the way
# ROSCO 2.10 reads them, and fail on errors (an unstable tuning a fowt-tune file declares,
# a sign ROSCO would misread, a file ROSCO would reject). Codes: docs/findings.md.
# Use in your .pre-commit-config.yaml:
#   - repo: https://github.com/<owner>/fowt-tune
#     rev: <tag>
#     hooks:
#       - id: fowt-tune-check
#         # args: [--strict, --allow, omega_nmpz]
-   id: fowt-tune-check
    name: fowt-tune check (ROSCO DISCON.IN)
    description: Check ROSCO 2.10 DISCON.IN files for what ROSCO silently misreads and for unstable tunings.
    entry: fowt-tune check
    language: python
    files: \.IN$
    require_serial: false
