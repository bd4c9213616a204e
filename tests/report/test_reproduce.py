"""The reproduction report: every claim with the status evaluate_claims gives, every figure."""

import re

import pytest
from test_claims import CASES, all_results, synthetic

from uvms.report.claims import evaluate_claims, thesis_claims
from uvms.report.reproduce import write_reproduction

HTML_ROW = re.compile(r'<tr id="claim-(C\d+)" class="(\w+)">.*?<td class="status">([A-Z ]+)</td>')
IMG = re.compile(r'<img src="([^"]+)"')


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """All five cases, line-contact's force settling at 8 N (C1 fails)."""
    results = all_results(**{"line-contact": synthetic("line-contact", force_z=-8.0)})
    out = tmp_path_factory.mktemp("reproduce")
    return results, out, write_reproduction(results, out)


def _md_status(md):
    rows = {}
    for line in md.splitlines():
        m = re.match(r"\| (C\d+) \|", line)
        if m:
            rows[m.group(1)] = line.rstrip(" |").rsplit("| ", 1)[1]
    return rows


def test_counts_agree_with_evaluate_claims(report):
    results, _, summary = report
    statuses = [m.status for _, m in evaluate_claims(results)]
    assert (summary.n_pass, summary.n_fail, summary.n_not_run) == (19, 1, 0)
    assert summary.n_pass == statuses.count("PASS")
    assert summary.n_fail == statuses.count("FAIL")


def test_markdown_lists_every_claim_with_its_status(report):
    results, _, summary = report
    md = summary.md_path.read_text(encoding="utf-8")
    expected = {c.id: m.status for c, m in evaluate_claims(results)}
    assert _md_status(md) == expected
    assert expected["C1"] == "FAIL"
    assert "**19 PASS, 1 FAIL, 0 NOT RUN** of 20 claims." in md


def test_html_lists_every_claim_with_its_status_and_colour(report):
    results, _, summary = report
    page = summary.html_path.read_text(encoding="utf-8")
    rows = {cid: (cls, status) for cid, cls, status in HTML_ROW.findall(page)}
    expected = {c.id: m.status for c, m in evaluate_claims(results)}
    assert {cid: status for cid, (_, status) in rows.items()} == expected
    assert all(cls == status.lower() for cls, status in rows.values())
    assert "<style>" in page and "tr.fail td.status" in page


def test_claim_text_is_escaped_in_html(report):
    _, _, summary = report
    page = summary.html_path.read_text(encoding="utf-8")
    # C13's tolerance has "<" in it; it must appear escaped, never as a raw tag opener
    assert "final error is &lt; 0.333" in page
    assert "final error is < 0.333" not in page


def test_every_thesis_figure_and_fig_6_5_is_written_and_linked(report):
    _, out, summary = report
    names = {p.name for p in summary.figure_paths}
    expected = {f"fig_7_{k}.png" for k in range(1, 22)} | {f"fig_8_{k}.png" for k in range(1, 13)}
    assert names == expected | {"fig_6_5.png"}
    assert all(p.is_file() and p.stat().st_size > 1000 for p in summary.figure_paths)
    page = summary.html_path.read_text(encoding="utf-8")
    srcs = IMG.findall(page)
    assert sorted(srcs) == sorted(p.relative_to(out).as_posix() for p in summary.figure_paths)
    md = summary.md_path.read_text(encoding="utf-8")
    assert all(f"]({src})" in md for src in srcs)


def test_header_states_the_assumed_numbers(report):
    results, _, summary = report
    md = summary.md_path.read_text(encoding="utf-8")
    push = results["regulation"].scenario.pushes[0]
    assert f"{push.t_start_s:g}-{push.t_start_s + push.duration_s:g} s, (-8, -6, 0) N in w" in md
    assert "noise std force (0, 0, 0) N" in md
    assert "trapezoid 0-20 s, ramps 3 s" in md
    for case in CASES:
        assert f"| {case} | built-in {case} |" in md


def test_no_temporary_files_are_left(report):
    results, out, _ = report
    assert not [p for p in out.rglob("*") if p.name.endswith(".part")]
    expected = {"figures", "report.md", "report.html"} | set(results)  # NAME/replay.html
    assert {p.name for p in out.iterdir()} == expected


def test_missing_cases_are_reported_not_run(tmp_path):
    results = {"line-approach": synthetic("line-approach")}
    summary = write_reproduction(results, tmp_path)
    n_claims = len(thesis_claims())
    assert (summary.n_pass, summary.n_fail, summary.n_not_run) == (3, 0, n_claims - 3)
    md_rows = _md_status(summary.md_path.read_text(encoding="utf-8"))
    assert md_rows["C9"] == "NOT RUN"  # needs line-contact too
    assert md_rows["C1"] == "NOT RUN" and md_rows["C6"] == "PASS"
    page = summary.html_path.read_text(encoding="utf-8")
    assert ("C9", "notrun", "NOT RUN") in HTML_ROW.findall(page)
    assert {p.name for p in summary.figure_paths} == {f"fig_7_{k}.png" for k in range(8, 15)} | {
        "fig_6_5.png"
    }
