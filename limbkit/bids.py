"""Run the official BIDS validator and collect its findings.

The validator is the ``bids-validator-deno`` package (a Deno bundle of the reference validator with the BIDS
schema built in; it works offline). This module only finds the executable, runs it with JSON output and turns the
result into :class:`ValidationIssue` objects; :func:`limbkit.recording.validate_dataset` adds limbkit's own
checks on top and returns a :class:`ValidationReport`.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

#: The BIDS version written into ``dataset_description.json``: the one the pinned validator
#: (bids-validator-deno 3.0.2, schema 1.2.7) implements.
BIDS_VERSION = "1.11.1"

#: Name of the executable installed by the ``bids-validator-deno`` package.
VALIDATOR_EXECUTABLE = "bids-validator-deno"

#: Environment variable that may point at another validator executable.
VALIDATOR_ENV_VAR = "LIMBKIT_BIDS_VALIDATOR"


@dataclass(frozen=True)
class ValidationIssue:
    """One finding about a dataset.

    Attributes
    ----------
    source : str
        ``"bids"`` for the official validator, ``"limbkit"`` for limbkit's own checks.
    code : str
        Short machine-readable code, e.g. ``"SIDECAR_KEY_RECOMMENDED"`` or ``"CHANNEL_NAME"``.
    message : str
        Human-readable explanation.
    location : str
        File the issue is about, relative to the dataset root where possible ("" when dataset-wide).
    severity : str
        ``"error"`` or ``"warning"``.
    """

    source: str
    code: str
    message: str
    location: str = ""
    severity: str = "error"

    def format(self) -> str:
        """Return one readable line for this issue."""
        where = f" [{self.location}]" if self.location else ""
        return f"{self.source}:{self.code}{where}: {self.message}"


@dataclass
class ValidationReport:
    """Result of validating a dataset: the official validator's issues plus limbkit's own.

    Attributes
    ----------
    root : Path
        Dataset root that was validated.
    errors, warnings : list of ValidationIssue
        Findings by severity.
    validator_version : str or None
        Version string reported by the official validator (None when it was not run).
    """

    root: Path
    errors: list[ValidationIssue] = field(default_factory=list)
    warnings: list[ValidationIssue] = field(default_factory=list)
    validator_version: str | None = None

    @property
    def ok(self) -> bool:
        """True when there is no error (warnings allowed)."""
        return not self.errors

    def bids_errors(self) -> list[ValidationIssue]:
        """Errors reported by the official validator only."""
        return [issue for issue in self.errors if issue.source == "bids"]

    def add(self, issue: ValidationIssue) -> None:
        """File an issue under errors or warnings according to its severity."""
        (self.errors if issue.severity == "error" else self.warnings).append(issue)

    def format(self, max_per_code: int = 5) -> str:
        """Readable summary: counts, then the issues grouped by code (at most ``max_per_code`` shown each)."""
        validator = self.validator_version or "not run"
        lines = [
            f"Dataset {self.root}: {len(self.errors)} error(s), {len(self.warnings)} warning(s) "
            f"(BIDS validator: {validator})"
        ]
        for title, issues in (("Errors", self.errors), ("Warnings", self.warnings)):
            if not issues:
                continue
            lines.append(f"{title}:")
            by_code: dict[tuple[str, str], list[ValidationIssue]] = {}
            for issue in issues:
                by_code.setdefault((issue.source, issue.code), []).append(issue)
            for (source, code), group in by_code.items():
                lines.append(f"  {source}:{code} ({len(group)})")
                for issue in group[:max_per_code]:
                    where = f"{issue.location}: " if issue.location else ""
                    lines.append(f"    - {where}{issue.message}")
                if len(group) > max_per_code:
                    lines.append(f"    ... and {len(group) - max_per_code} more")
        return "\n".join(lines)


def find_bids_validator() -> Path | None:
    """Locate the ``bids-validator-deno`` executable.

    Looked up, in order: the ``LIMBKIT_BIDS_VALIDATOR`` environment variable, the folder of the running Python
    interpreter (where pip installs console scripts of the same environment), then ``PATH``.

    Returns
    -------
    Path or None
        The executable, or None when it is not installed.
    """
    override = os.environ.get(VALIDATOR_ENV_VAR)
    if override:
        return Path(override)
    beside_python = Path(sys.executable).parent / VALIDATOR_EXECUTABLE
    if beside_python.is_file():
        return beside_python
    on_path = shutil.which(VALIDATOR_EXECUTABLE)
    return Path(on_path) if on_path else None


def _message_of(issue: dict, code_messages: dict) -> str:
    parts = []
    general = code_messages.get(issue.get("code", ""), "")
    if general:
        parts.append(general.strip())
    specific = issue.get("issueMessage")
    if specific and specific.strip() not in parts:
        parts.append(specific.strip())
    if issue.get("subCode"):
        parts.append(f"(field {issue['subCode']})")
    if issue.get("line") is not None:
        parts.append(f"(line {issue['line']})")
    # The validator's texts are wrapped over several lines; one line per issue reads better in a report.
    return " ".join(" ".join(parts).split()) or issue.get("code", "unknown issue")


def parse_validator_json(text: str) -> tuple[list[ValidationIssue], str | None]:
    """Turn the validator's ``--format json`` output into issues.

    Parameters
    ----------
    text : str
        Standard output of the validator.

    Returns
    -------
    issues : list of ValidationIssue
        Errors and warnings (issues the validator marks ``ignore`` are dropped, as the validator itself does).
    schema_version : str or None
        Schema version named in the summary.
    """
    try:
        result = json.loads(text)
    except json.JSONDecodeError as exc:
        head = text[:500]
        raise RuntimeError(f"BIDS validator output is not JSON ({exc}); output starts: {head!r}") from exc
    block = result.get("issues", {})
    code_messages = block.get("codeMessages", {})
    issues = []
    for raw in block.get("issues", []):
        severity = raw.get("severity", "error")
        if severity not in ("error", "warning"):
            continue
        location = raw.get("location") or ", ".join(raw.get("affects", []) or [])
        issues.append(
            ValidationIssue(
                source="bids",
                code=raw.get("code", "UNKNOWN"),
                message=_message_of(raw, code_messages),
                location=location.lstrip("/"),
                severity=severity,
            )
        )
    schema_version = result.get("summary", {}).get("schemaVersion")
    return issues, schema_version


def run_bids_validator(
    root: Path, *, max_rows: int = 1000, executable: Path | None = None, timeout_s: float = 600.0
) -> tuple[list[ValidationIssue], str]:
    """Run the official BIDS validator on a dataset.

    Parameters
    ----------
    root : Path
        Dataset root (the folder holding ``dataset_description.json``).
    max_rows : int
        Rows of each TSV file the validator checks (its default is 1000; -1 checks every row).
    executable : Path, optional
        Validator to run; found with :func:`find_bids_validator` when omitted.
    timeout_s : float
        Give up after this many seconds.

    Returns
    -------
    issues : list of ValidationIssue
    version : str
        ``"bids-validator <version>, schema <schema version>"``.

    Raises
    ------
    FileNotFoundError
        When the validator is not installed.
    RuntimeError
        When it does not produce JSON.
    """
    exe = executable or find_bids_validator()
    if exe is None:
        raise FileNotFoundError(
            f"the BIDS validator executable '{VALIDATOR_EXECUTABLE}' was not found next to "
            f"{sys.executable} nor on PATH; install it with 'pip install bids-validator-deno' "
            f"or set {VALIDATOR_ENV_VAR}"
        )
    command = [str(exe), "--format", "json", "--max-rows", str(int(max_rows)), str(Path(root))]
    # The validator exits non-zero when it finds errors; the JSON on stdout is what matters.
    completed = subprocess.run(command, capture_output=True, text=True, timeout=timeout_s, check=False)
    if not completed.stdout.strip():
        raise RuntimeError(
            f"BIDS validator produced no output (exit code {completed.returncode}): {completed.stderr[:1000]}"
        )
    issues, schema_version = parse_validator_json(completed.stdout)
    version_run = subprocess.run([str(exe), "--version"], capture_output=True, text=True, timeout=60, check=False)
    # The version line carries terminal colour codes ("\x1b[94m3.0.2\x1b[39m"); strip them.
    version_text = re.sub(r"\x1b\[[0-9;]*m", "", version_run.stdout).split()
    version = version_text[-1] if version_text else "unknown"
    return issues, f"bids-validator {version}, schema {schema_version}"
