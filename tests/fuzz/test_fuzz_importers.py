"""Fuzzing the configuration readers (OSP-IS, SSP, FMU) through ``read_structure``.

Law: for every input file, ``read_structure`` returns a structure, or raises
``LoadError`` whose every diagnostic has a file, a line >= 1 and a message. No other
exception, no hang. Inputs: mutations of valid configurations (truncation, byte flips,
inserted markup, entity references and declarations, huge attributes), random bytes,
zip archives with bad members (missing, corrupt, lying about their size), and every
time of a configuration replaced by hostile numbers (exponents of a billion, digit
strings of 100,000, signs, and the exactly-at-the-bound cases).
"""

from __future__ import annotations

import random
import re
import struct
import tempfile
import zipfile
from fractions import Fraction
from pathlib import Path as FsPath

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sla_sea.diagnostics import LoadError
from sla_sea.importers import read_structure
from sla_sea.importers.units import MAX_SECONDS, parse_time
from sla_sea.loader import LoadLimits
from tests.fuzz.harness import deadline

ROOT = FsPath(__file__).resolve().parents[2]
SEEDS = {
    "OspSystemStructure.xml": (ROOT / "examples/rrosace-osp/OspSystemStructure.xml").read_bytes(),
    "SystemStructure.ssd": (ROOT / "examples/rrosace-ssp/SystemStructure.ssd").read_bytes(),
    "m.xml": b'<fmiModelDescription fmiVersion="3.0" modelName="m"><ModelVariables>'
    b'<Float64 name="u" valueReference="1" causality="input"/><Clock name="c"'
    b' valueReference="2" intervalVariability="constant" intervalDecimal="0.01"/>'
    b"</ModelVariables></fmiModelDescription>",
}
INSERTS = (
    b"<!DOCTYPE x [<!ENTITY a SYSTEM 'file:///etc/passwd'>]>",
    b"&a;",
    b"&#0;",
    b"<![CDATA[",
    b"<x y='" + b"z" * 100_000 + b"'/>",
    b"</Simulators>",
    b'<Simulator name="" stepSize="nan"/>',
    b'<VariableConnection><Variable simulator="x"/></VariableConnection>',
    b'<ssd:Connection startElement="nowhere" startConnector="y"/>',
    b'stepSize="-1e400"',
    b'stepSize="1e-99999999"',
    b'stepSize="1e999999999"',
    b'stepSize="0.' + b"1" * 100_000 + b'"',
    b"<BaseStepSize>1e-99999999</BaseStepSize>",
    b'<osp:StepSizeHint value="9e999999999"/>',
    b'baseStepSize="' + b"9" * 5000 + b'"',
    b"\xff\xfe",
    b"\x00",
)
#: Where a configuration writes a time: its attribute or element text, by pattern.
TIME_SITES = (
    (rb'stepSize="[^"]*"', b'stepSize="%s"'),
    (rb"<BaseStepSize>[^<]*</BaseStepSize>", b"<BaseStepSize>%s</BaseStepSize>"),
    (rb'baseStepSize="[^"]*"', b'baseStepSize="%s"'),
    (rb'intervalDecimal="[^"]*"', b'intervalDecimal="%s"'),
)
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
LIMITS = LoadLimits(max_bytes=1 << 20, max_nodes=20_000, max_depth=50)


def _mutate(data: bytes, rng: random.Random) -> bytes:
    kind = rng.randrange(4)
    pos = rng.randrange(len(data) + 1)
    if kind == 0:
        return data[:pos]
    if kind == 1:
        out = bytearray(data)
        for _ in range(rng.randrange(1, 8)):
            if out:
                out[rng.randrange(len(out))] = rng.randrange(256)
        return bytes(out)
    if kind == 2:
        return data[:pos] + rng.choice(INSERTS) + data[pos:]
    return data.replace(b'"', b"'", rng.randrange(1, 50))


def _assert_property(path: FsPath) -> None:
    with deadline():
        try:
            read_structure(path, limits=LIMITS)
        except LoadError as exc:
            assert exc.diagnostics
            for d in exc.diagnostics:
                assert d.message and d.span is not None and d.span.line >= 1, d


def hostile_numbers() -> st.SearchStrategy[str]:
    """Numbers a hostile file writes: huge exponents, long digit strings, and plain ones."""
    digits = st.text("0123456789", min_size=1, max_size=120_000)
    exponent = st.integers(-(10**12), 10**12).map(str) | st.text("0123456789", max_size=40)
    return st.one_of(
        st.builds(lambda m, e: f"{m}e{e}", st.sampled_from(["1", "9.5", "-1", "0"]), exponent),
        st.builds(lambda d: f"0.{d}", digits),
        digits,
        st.builds(
            lambda d, e: f"{d}.{d}E{e}", st.text("0123456789", min_size=1, max_size=70), exponent
        ),
        st.sampled_from(["0.0", "-0", "1e-9", "1e-10", "9223372036854775807", "1e18", ".", "e5"]),
    )


class TestFuzzReaders:
    @FUZZ
    @given(st.sampled_from(sorted(SEEDS)), st.integers(0, len(TIME_SITES) - 1), hostile_numbers())
    def test_hostile_numbers_in_every_time(self, name: str, site: int, number: str) -> None:
        """Every time of a seed replaced by a hostile number: refused, located, at once."""
        pattern, form = TIME_SITES[site]
        data = re.sub(pattern, form.replace(b"%s", number.encode()), SEEDS[name])
        with tempfile.TemporaryDirectory() as tmp:
            path = FsPath(tmp) / name
            path.write_bytes(data)
            _assert_property(path)

    @settings(max_examples=300, deadline=None)
    @given(hostile_numbers())
    def test_parse_time_is_bounded(self, number: str) -> None:
        """A time, or the reason it is not one, for any text, within the deadline."""
        with deadline(5):
            value = parse_time(number)
        assert isinstance(value, (str, Fraction))
        if isinstance(value, Fraction):
            assert abs(value) <= MAX_SECONDS

    @FUZZ
    @given(st.sampled_from(sorted(SEEDS)), st.integers(0, 2**32 - 1))
    def test_mutated_configurations(self, name: str, seed: int) -> None:
        """A mutated configuration loads or is refused with located diagnostics."""
        with tempfile.TemporaryDirectory() as tmp:
            path = FsPath(tmp) / name
            path.write_bytes(_mutate(SEEDS[name], random.Random(seed)))
            _assert_property(path)

    @FUZZ
    @given(st.binary(max_size=2000), st.sampled_from([".xml", ".ssd", ".ssp", ".fmu"]))
    def test_random_bytes(self, data: bytes, suffix: str) -> None:
        with tempfile.TemporaryDirectory() as tmp:
            path = FsPath(tmp) / f"f{suffix}"
            path.write_bytes(data)
            _assert_property(path)

    @FUZZ
    @given(st.integers(0, 2**32 - 1))
    def test_archives_with_bad_members(self, seed: int) -> None:
        """An .ssp whose SSD and FMU members are mutated, missing or stored corrupt."""
        rng = random.Random(seed)
        with tempfile.TemporaryDirectory() as tmp:
            path = FsPath(tmp) / "system.ssp"
            _bad_archive(path, rng)
            _assert_property(path)


def _bad_archive(path: FsPath, rng: random.Random) -> None:
    """An .ssp whose members are mutated, missing, or whose bytes are corrupted."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        if rng.random() < 0.8:
            zf.writestr("SystemStructure.ssd", _mutate(SEEDS["SystemStructure.ssd"], rng))
        if rng.random() < 0.5:
            zf.writestr("resources/engine.fmu", _mutate(SEEDS["m.xml"], rng))
    if rng.random() < 0.5:
        raw = bytearray(path.read_bytes())
        for _ in range(rng.randrange(1, 6)):
            raw[rng.randrange(len(raw))] = rng.randrange(256)
        path.write_bytes(bytes(raw))


def test_zip_bomb_is_refused_without_inflating(tmp_path: FsPath) -> None:
    """A 20 MB run of spaces compresses to ~20 kB; the 1 MiB bound refuses it by its
    declared size, before any inflation."""
    path = tmp_path / "bomb.ssp"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", b"<a>" + b" " * 20_000_000 + b"</a>")
    assert path.stat().st_size < 100_000
    with pytest.raises(LoadError) as exc:
        read_structure(path, limits=LIMITS)
    assert [d.code for d in exc.value.diagnostics] == ["E122"]


def test_zip_lying_about_its_size_is_refused(tmp_path: FsPath) -> None:
    """The same bomb with its declared sizes patched to 100 bytes: inflation stops at the
    bound (or at the declared size, where the CRC check fails), never at 20 MB."""
    path = tmp_path / "liar.ssp"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", b"<a>" + b" " * 20_000_000 + b"</a>")
    raw = bytearray(path.read_bytes())
    # Uncompressed size: offset 22 of the local header, offset 24 of the central one.
    raw[22:26] = struct.pack("<I", 100)
    central = raw.rfind(b"PK\x01\x02")
    raw[central + 24 : central + 28] = struct.pack("<I", 100)
    path.write_bytes(bytes(raw))
    with pytest.raises(LoadError) as exc:
        read_structure(path, limits=LIMITS)
    assert [d.code for d in exc.value.diagnostics] == ["E122"]


class TestFuzzRegressions:
    """Tracebacks the fuzzer found, each fixed where the bug was."""

    def test_corrupt_deflate_stream_is_e122(self, tmp_path: FsPath) -> None:
        """A flipped byte inside deflated data made zlib raise `zlib.error` (fixed in
        `importers.archive`)."""
        path = tmp_path / "s.ssp"
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("SystemStructure.ssd", SEEDS["SystemStructure.ssd"])
        raw = bytearray(path.read_bytes())
        start = 30 + len("SystemStructure.ssd")  # the local header, then the data
        for k in range(start + 10, start + 400, 7):
            raw[k] ^= 0x5A
        path.write_bytes(bytes(raw))
        with pytest.raises(LoadError) as exc:
            read_structure(path, limits=LIMITS)
        assert [d.code for d in exc.value.diagnostics] == ["E122"]

    def test_unknown_encoding_is_e120(self, tmp_path: FsPath) -> None:
        """`encoding="utf-D"` made expat raise `LookupError` (fixed in `importers.xmlsafe`)."""
        path = tmp_path / "OspSystemStructure.xml"
        path.write_bytes(b'<?xml version="1.0" encoding="utf-D"?><OspSystemStructure/>')
        with pytest.raises(LoadError) as exc:
            read_structure(path, limits=LIMITS)
        (d,) = exc.value.diagnostics
        assert (d.code, str(d.span)) == ("E120", f"{path}:1:1")
