# pre-commit (https://pre-commit.com) hooks this repository provides. In a project's
# .pre-commit-config.yaml:
#
#   - repo: <this repository's URL>
#     rev: <a tag or commit>
#     hooks:
#       - id: swaygen-check
#         args: [spec, -o, out]   # optional: the sources and the output folder (the defaults)
#
- id: swaygen-check
  name: swaygen build --check (generated shaders up to date)
  description: >-
    Fails when the committed generated shaders are stale: what `swaygen build` would write
    differs from out/. Fix: run `swaygen build` and commit the result.
  entry: swaygen build --check
  language: python
  # An effect source or a generated file: the check compiles every source whichever changed,
  # so no file names are passed. A project whose output folder is not out/ sets its own `files`.
  files: '(\.sway$|^out/)'
  pass_filenames: false
