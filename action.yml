# The gate as a composite GitHub Action (docs/ci.md, "GitHub Actions: the sla_sea action"):
#
#   - uses: <owner>/sla_sea@v0.2.0
#     with:
#       model: model.yaml
#       mappings: mappings/*.yaml
#
# Installs sla_sea from this action's own copy into a venv of its own, checks
# every mapping (annotations on the pull request), writes the HTML report and
# uploads it as an artifact, and fails the job with sla-check's exit code:
# 0 every constraint holds, 1 a constraint is violated, 2 bad input, 3 internal error.
# Inputs reach the scripts through `env:` only, never pasted into a script.
name: sla-check
description: Check that each SEA mapping keeps the latency and coincidence constraints of an SLA (sla_sea), with an HTML report as an artifact
branding:
  icon: check-circle
  color: blue
inputs:
  model:
    description: The model file (model.yaml)
    required: true
  mappings:
    description: The mapping files, separated by spaces or newlines; each word is a shell glob (mappings/*.yaml)
    required: true
  format:
    description: "The format of the gate's output in the log: github (annotations on the changed lines), text, json, junit, sarif"
    default: github
  args:
    description: More arguments for sla-check, split at whitespace, e.g. --strict or --max-instances 5000000
    default: ""
  report:
    description: Where to write the HTML report (relative to working-directory)
    default: sla-check.html
  artifact-name:
    description: The name of the uploaded artifact (give each use in a workflow run its own)
    default: sla-check-report
  working-directory:
    description: The folder the files are named from
    default: .
  python-version:
    description: Set up this Python (actions/setup-python) first; empty to use the python3 on PATH (3.10 or later)
    default: ""
  install:
    description: What pip installs into the action's venv; empty for this action's own copy of sla_sea, `none` for the sla-check already on PATH
    default: ""
outputs:
  exit-code:
    description: "sla-check's exit code: 0 every constraint holds, 1 a constraint is violated, 2 bad input, 3 internal error"
    value: ${{ steps.gate.outputs.exit-code }}
  report:
    description: The absolute path of the HTML report
    value: ${{ steps.gate.outputs.report }}
runs:
  using: composite
  steps:
    - name: Set up Python
      if: inputs.python-version != ''
      uses: actions/setup-python@v5
      with:
        python-version: ${{ inputs.python-version }}
    - name: Install sla_sea
      shell: bash
      env:
        SLA_INSTALL: ${{ inputs.install }}
      run: |
        if [ "$SLA_INSTALL" = none ]; then
          if ! command -v sla-check; then
            echo "::error::install is none, and no sla-check is on PATH"
            exit 1
          fi
          sla-check --version
          exit 0
        fi
        python=$(command -v python3 || command -v python)
        venv="$RUNNER_TEMP/sla-sea-venv"
        "$python" -m venv "$venv"
        bin="$venv/bin"
        if [ -d "$venv/Scripts" ]; then bin="$venv/Scripts"; fi
        "$bin/python" -m pip install --quiet --disable-pip-version-check "${SLA_INSTALL:-$GITHUB_ACTION_PATH}"
        echo "$bin" >> "$GITHUB_PATH"
        echo "$bin/sla-check: $("$bin/sla-check" --version)"
    - name: Check the constraints
      id: gate
      shell: bash
      working-directory: ${{ inputs.working-directory }}
      env:
        SLA_MODEL: ${{ inputs.model }}
        SLA_MAPPINGS: ${{ inputs.mappings }}
        SLA_FORMAT: ${{ inputs.format }}
        SLA_ARGS: ${{ inputs.args }}
        SLA_REPORT: ${{ inputs.report }}
        SLA_ARTIFACT: ${{ inputs.artifact-name }}
      run: |
        # Mappings are split and globbed; extra arguments only split.
        mappings=($SLA_MAPPINGS)
        set -f
        extra=($SLA_ARGS)
        set +f
        case "$SLA_REPORT" in
          /*) report=$SLA_REPORT ;;
          *) report="$PWD/$SLA_REPORT" ;;
        esac
        # A folder the report names is made; if that fails, sla-check says why.
        mkdir -p "$(dirname "$report")" 2>/dev/null || true
        set +e
        sla-check "$SLA_MODEL" "${mappings[@]}" --format "$SLA_FORMAT" "${extra[@]}"
        gate=$?
        sla-check "$SLA_MODEL" "${mappings[@]}" "${extra[@]}" --format html -o "$report" \
          >/dev/null 2>"$RUNNER_TEMP/sla-check-report.err"
        written=$?
        set -e
        # The gate decides; a report that could not be written fails the job too.
        code=$gate
        if [ "$written" -gt "$gate" ]; then
          cat "$RUNNER_TEMP/sla-check-report.err" >&2
          code=$written
        fi
        echo "exit-code=$code" >> "$GITHUB_OUTPUT"
        echo "report=$report" >> "$GITHUB_OUTPUT"
        case "$code" in
          0) verdict="every constraint holds" ;;
          1) verdict="a constraint is violated" ;;
          2) verdict="bad input" ;;
          *) verdict="internal error" ;;
        esac
        echo "sla-check: exit $code, $verdict (the HTML report is the artifact \`$SLA_ARTIFACT\`)" >> "$GITHUB_STEP_SUMMARY"
    - name: Upload the HTML report
      if: always() && steps.gate.outputs.report != ''
      uses: actions/upload-artifact@v4
      with:
        name: ${{ inputs.artifact-name }}
        path: ${{ steps.gate.outputs.report }}
        if-no-files-found: warn
    - name: Verdict
      shell: bash
      env:
        SLA_EXIT: ${{ steps.gate.outputs.exit-code }}
      run: exit "$SLA_EXIT"
