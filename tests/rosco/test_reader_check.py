"""Reader (ROSCO's rules) and `fowt-tune check` on good and malformed DISCON.IN files."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from fowt_tune.cli.check import check
from fowt_tune.rosco.check import check_discon, failed
from fowt_tune.readers.cp_surface import read_cp_surface
from fowt_tune.readers.discon import parse_discon, read_discon, split_words
from fowt_tune.inputs.errors import InputError

from .test_writer import CP_SRC, TEMPLATE, make_result, write_discon


@pytest.fixture
def discon(tmp_path):
    """A rendered IEA-15 DISCON.IN (Cp file next to it in ../data)."""
    return write_discon(tmp_path)


def edit(path, old, new, count=1):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, count))


def line_of(path, name):
    return next(ln for ln in path.read_text().split("\n")
                if not ln.startswith("!") and f"! {name} " in ln)


def codes(findings, severity=None):
    return {f.code for f in findings if severity is None or f.severity == severity}


def run_cli(*args):
    return CliRunner().invoke(check, [str(a) for a in args])


def test_words_like_rosco():
    assert split_words('"a/b.txt"   ! PerfFileName - x') == ["a/b.txt", "PerfFileName", "-", "x"]
    assert split_words("1,2;3\t4!5'6") == ["1", "2", "3", "4", "5", "6"]
    assert len(split_words("x" * 300)[0]) == 200


def test_a_line_is_split_once_into_the_words_rosco_finds():
    """parse_discon splits each line once, before and after its first '!', and indexes the
    words of both parts for ROSCO's FindLine: the same words as GetWords of the line's first
    2048 characters ('!' is a separator), for any mix of separators, comments and lengths."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    from fowt_tune.readers.discon import MAX_LINE_LENGTH, _scan_text

    pieces = st.sampled_from(["1.5", "x", "Fl_Kp", "!", " ", "  ", ",", ";", "'", '"', "\t",
                              "!!", "#", "-2", "1*3", "a" * 250, "b" * 1200])

    @settings(max_examples=300, deadline=None)
    @given(st.lists(pieces, max_size=12))
    def check(parts):
        line = "".join(parts)
        _, words, _ = _scan_text(line)
        assert list(words) == split_words(line[:MAX_LINE_LENGTH])

    check()


def test_shipped_file_reads_like_rosco():
    d = read_discon(TEMPLATE)
    assert all(p.ok for p in d.parameters.values())
    assert d.rosco_version == "2.10.6"
    assert d["PC_GS_n"] == 30 and len(d["PC_GS_KP"]) == 30
    assert d["PC_GS_KP"][0] == -1.143
    assert d["Fl_Kp"] == (-9.1984,) and d["fl_mode"] == 2   # names are case-insensitive
    assert d["PerfTableSize"] == (36, 26)
    assert d.duplicates() == {} and d.unknown() == []
    assert read_cp_surface(CP_SRC, strict=True).table_size == (36, 26)


def test_clean_file_passes_cli(discon):
    # the file is well formed: what ROSCO reads raises no error, and the only warning is
    # the k_P sign change the test schedule has at its last points
    assert codes(check_discon(discon), "error") == set()
    assert codes(check_discon(discon), "warning") == {"k_P_sign_change"}
    # its header declares the (ideal-loop) verdicts: 12 m/s is unstable, which fails the gate
    res = run_cli(discon)
    assert res.exit_code == 1 and "[unstable]" in res.output, res.output
    res = run_cli(discon, "--allow", "unstable")
    assert res.exit_code == 0, res.output
    data = json.loads(run_cli(discon, "--format", "json", "--allow", "unstable").output)
    assert data["ok"] is True and data["schema_version"]
    assert {f["severity"] for f in data["findings"] if not f["allowed"]} <= {"note", "warning"}
    assert run_cli(discon, "--allow", "unstable", "--strict").exit_code == 1


def test_duplicate_last_wins(discon):
    edit(discon, line_of(discon, "PC_MaxPit"),
         line_of(discon, "PC_MaxPit") + "\n1.0                 ! PC_MaxPit - again")
    d = read_discon(discon)
    assert d["PC_MaxPit"] == 1.0
    f = [x for x in check_discon(discon) if x.code == "duplicate"]
    assert len(f) == 1 and f[0].severity == "error" and "last one" in f[0].message
    assert run_cli(discon).exit_code == 1


def test_unknown_name_is_flagged_not_fatal(discon):
    discon.write_text(discon.read_text() + "3.0  ! PC_MaxPitt - typo\n")
    f = check_discon(discon)
    assert "unknown_name" in codes(f, "warning") and not failed(f)
    # (--allow unstable: the test schedule's header declares an unstable point, an error)
    assert run_cli(discon, "--allow", "unstable").exit_code == 0
    assert run_cli(discon, "--allow", "unstable", "--strict").exit_code == 1


def test_missing_line(discon):
    edit(discon, line_of(discon, "VS_RtTq") + "\n", "")
    f = check_discon(discon)
    msg = [x for x in f if x.code == "missing" and x.name == "VS_RtTq"]
    assert msg and msg[0].severity == "error"
    res = run_cli(discon)
    assert res.exit_code == 1 and "VS_RtTq is missing" in res.output


def test_short_array(discon):
    old = line_of(discon, "PC_GS_KP")
    vals, _, comment = old.partition("!")
    short = " ".join(vals.split()[:-1]) + "   !" + comment
    edit(discon, old, short)
    d = read_discon(discon)
    assert d.parameters["PC_GS_KP"].line is None          # ROSCO: "missing"
    f = [x for x in check_discon(discon) if x.code == "array_length"]
    assert f and f[0].name == "PC_GS_KP" and f[0].line is not None
    assert "13 value(s) but ROSCO expects 14" in f[0].message
    res = run_cli(discon)
    assert res.exit_code == 1 and "PC_GS_KP has 13 value(s)" in res.output


def test_non_numeric_value(discon):
    old = line_of(discon, "PC_MaxRat")
    edit(discon, old, "fast" + old[len(old.split()[0]):])
    f = [x for x in check_discon(discon) if x.code == "bad_value"]
    assert f and f[0].name == "PC_MaxRat" and "'fast'" in f[0].message
    assert run_cli(discon).exit_code == 1
    old = line_of(discon, "PC_GS_n")
    edit(discon, old, "14.0" + old[len(old.split()[0]):])          # REAL for an INTEGER
    assert "INTEGER" in " ".join(x.message for x in check_discon(discon))


def test_missing_cp_file_is_reported_without_crash(discon):
    (discon.parent.parent / "data" / "Cp_Ct_Cq.IEA15MW.txt").unlink()
    f = check_discon(discon)
    assert "perf_file" in codes(f, "error")
    res = run_cli(discon)
    assert res.exit_code == 1 and "not found" in res.output and "Traceback" not in res.output


def test_perf_table_size_disagrees(discon):
    old = line_of(discon, "PerfTableSize")
    edit(discon, old, "36   25" + old[len(" ".join(old.split()[:2])):])
    f = [x for x in check_discon(discon) if x.code == "perf_size"]
    assert f and "36 pitch angles, 26 TSRs" in f[0].message


def test_not_increasing_and_signs(discon):
    d = read_discon(discon)
    ang = list(d["PC_GS_angles"])
    ang[3], ang[4] = ang[4], ang[3]
    old = line_of(discon, "PC_GS_angles")
    edit(discon, old, "   ".join(repr(a) for a in ang) + "  !" + old.partition("!")[2])
    u = list(d["Fl_U"])
    u[2] = u[1]
    old = line_of(discon, "Fl_U")
    edit(discon, old, "   ".join(repr(a) for a in u) + "  !" + old.partition("!")[2])
    kp = [abs(k) for k in d["PC_GS_KP"]]
    old = line_of(discon, "PC_GS_KP")
    edit(discon, old, "   ".join(repr(a) for a in kp) + "  !" + old.partition("!")[2])
    ki = list(d["PC_GS_KI"])
    ki[0] = -ki[0]
    old = line_of(discon, "PC_GS_KI")
    edit(discon, old, "   ".join(repr(a) for a in ki) + "  !" + old.partition("!")[2])
    f = check_discon(discon)
    names = {(x.code, x.name) for x in f if x.severity == "error"}
    assert ("not_increasing", "PC_GS_angles") in names
    assert ("not_increasing", "Fl_U") in names
    assert ("sign", "PC_GS_KP") in names and ("sign", "PC_GS_KI") in names


def test_positive_fl_kp_warns(tmp_path):
    path = write_discon(tmp_path, make_result(k_beta=-2.0))
    f = check_discon(path)
    w = [x for x in f if x.code == "fl_sign"]
    assert w and w[0].severity == "warning" and "removes platform damping" in w[0].message
    ok = ("--allow", "unstable")  # the header's declared unstable point is an error
    assert run_cli(path, *ok).exit_code == 0 and run_cli(path, *ok, "--strict").exit_code == 1


def test_long_or_split_string(discon):
    old = line_of(discon, "PerfFileName")
    edit(discon, old, '"' + "x" * 250 + '.txt"   !' + old.partition("!")[2])
    assert "string_too_long" in codes(check_discon(discon), "error")
    edit(discon, '"' + "x" * 250 + '.txt"', '"my Cp.txt"')
    f = [x for x in check_discon(discon) if x.code == "string_split"]
    assert f and f[0].severity == "error" and "'my Cp.txt'" in f[0].message


def test_comment_line_shadows_a_parameter(discon):
    # ROSCO looks at word 2 for a scalar: this comment line is where it reads PC_MaxPit from
    discon.write_text(discon.read_text() + "! see PC_MaxPit above\n")
    d = read_discon(discon)
    assert d.parameters["PC_MaxPit"].line == len(d.lines)
    assert "shadowed" in codes(check_discon(discon), "error")


def test_unusable_input_exit_2(tmp_path):
    res = run_cli(tmp_path / "nope.IN")
    assert res.exit_code == 2 and res.output.startswith("error:") and "Traceback" not in res.output
    res = run_cli(tmp_path)
    assert res.exit_code == 2 and "folder" in res.output
    (tmp_path / "bin.IN").write_bytes(b"\0\1\2")
    res = run_cli(tmp_path / "bin.IN")
    assert res.exit_code == 2 and "not a text file" in res.output
    with pytest.raises(InputError):
        read_discon(tmp_path / "nope.IN")


def test_cp_file_option(discon, tmp_path):
    bad = tmp_path / "bad_cp.txt"
    bad.write_text("# x\n# y\n\n# Pitch\n0 1 2\n# TSR\n3 4\n")
    f = check_discon(discon, cp_file=bad)
    assert "perf_file" in codes(f, "error")
    assert run_cli(discon, "--cp-file", tmp_path / "missing.txt").exit_code == 2


def test_parse_keeps_line_numbers():
    d = parse_discon("! header\n\n2   ! Fl_Mode - x\n1  ! Fl_n\n-3.5 ! Fl_Kp\n")
    assert d.parameters["Fl_Mode"].line == 3 and d["Fl_Kp"] == (-3.5,)
    assert [(e.name, e.line) for e in d.entries] == [("Fl_Mode", 3), ("Fl_n", 4), ("Fl_Kp", 5)]


def test_fowt_tune_writes_no_line_that_check_notes(discon):
    """WE_CP_n and WE_CP (retired: ROSCO 2.10 does not read them) are not written, so a file
    fowt-tune wrote never draws a note about its own lines; a file that has them (ROSCO's
    toolbox still writes them) still does."""
    text = discon.read_text()
    assert "WE_CP_n" not in text and "! WE_CP " not in text
    assert "retired" not in codes(check_discon(discon))
    assert "retired" in codes(check_discon(TEMPLATE), "note")


def test_below_rated_rows_of_the_header_are_not_pitch_controlled(discon):
    """Below-rated rows of the header table carry no closed-loop verdict (ROSCO's pitch loop
    does not run there): '-' and 'not pitch-controlled'; check still reads the above-rated
    verdicts from the same table."""
    from fowt_tune.rosco.check import declared_table

    rows = [ln for ln in discon.read_text().splitlines() if ln.startswith("!      ")]
    below = [ln for ln in rows if ln.split()[2] == "no"]
    above = [ln for ln in rows if ln.split()[2] == "yes"]
    assert below and above  # make_result: above rated from 11 m/s
    assert all(ln.split()[3:6] == ["-", "-", "-"] and ln.endswith("not pitch-controlled")
               for ln in below)
    assert not any("not pitch-controlled" in ln for ln in above)
    table = declared_table(read_discon(discon))
    assert len(table) == len(rows)
    assert [r["U"] for r in table if r["above_rated"] == "yes"] == [ln.split()[1] for ln in above]
    assert next(r for r in table if r["U"] == "12")["stable"] == "no"  # make_result's 12 m/s


def test_k_p_sign_change_names_wind_speeds_or_pitch_angles(discon, tmp_path):
    """k_P_sign_change names the wind speeds of the positive PC_GS_KP entries (the header's
    above-rated rows, one per entry) in m/s, not entry numbers; a file without the table
    (ROSCO's own) gets the entries' PC_GS_angles in degrees."""
    import numpy as np

    disc = read_discon(discon)
    above = [float(ln.split()[1]) for ln in discon.read_text().splitlines()
             if ln.startswith("!      ") and ln.split()[2] == "yes"]
    kp = np.asarray(disc["PC_GS_KP"])
    positive = [w for w, k in zip(above, kp) if k > 0]
    assert positive == [23.0, 24.0]  # make_result's last two points
    found = next(f for f in check_discon(discon) if f.code == "k_P_sign_change")
    assert "at 23, 24 m/s" in found.message and "entries" not in found.message
    theirs = read_discon(TEMPLATE)
    angles = np.degrees(np.asarray(theirs["PC_GS_angles"]))[np.asarray(theirs["PC_GS_KP"]) > 0]
    found = next(f for f in check_discon(TEMPLATE) if f.code == "k_P_sign_change")
    assert ("PC_GS_angles " + ", ".join(f"{a:.3g}" for a in angles) + " deg") in found.message
