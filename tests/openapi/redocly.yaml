# Redocly CLI's recommended rules, plus the one later releases added to them: a schema's
# required properties must be defined. tests/openapi/lint_served.py fails on any warning.
extends:
  - recommended
rules:
  no-required-schema-properties-undefined: warn
