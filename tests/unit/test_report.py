"""The results front page (exleaf.studykit.report) on a small synthetic results folder."""

from pathlib import Path

import pytest

from exleaf.studykit.report import MAX_LINES, count_outcomes, write_results_page

ALPHA = """# Study 01: alpha

Question
    Does alpha predict the record?

| spring | NRMSE |
|---|---|
| a | 1 % |

## Against the targets

- a, linear: worst NRMSE 3.1 % — target < 5 % met.
- b, linear: worst NRMSE 7.2 % — target < 5 % **missed**.
- a remark without an outcome.

## Verdict

- **Forces within 5 %** (worst): 3 % → kind one: met, kind two: NOT within 5 %, kind three: within 5 %.
- the energy is larger (informative, not an outcome).

Target >= 50x: **met (92x)**.  Timings vary between runs.

Not met, or met only after a revision:

- case one: removes only 41 %.
- case two: removes only 39 %.
"""

BETA = """# Study 02: beta

Produced by `python studies/02_beta.py`.

## Checks

| claim | measured | holds |
|---|---|---|
| first | 0.87 % | yes |
| second | 2.4 % vs 0.2 % | **no** |
| third | 0.1 | - |
"""

BETA_SCRIPT = '''"""Study 02: beta.

Question
    Can beta emulate
    the spring?

Outputs (``results/beta/``)
    ``metrics.json``.
"""
'''

GAMMA = """# Study 00: gamma

Gamma's first paragraph asks
whether gamma works.

| spring | fit NRMSE | random NRMSE |
|---|---|---|
| a | 0.8 % | 1.6 % |
"""

CAMPAIGN = """# Campaign spring_only

Spring-only rig: two laws on three signals.

Runs: 4 (4 ok, 0 failed, 0 pending). Table: `runs.csv`.

## Mean metrics per model

| stage | engine | solver | model | mean nrmse | mean peak_error | runs | mean cost [ms] |
|---|---|---|---|---|---|---|---|
| spring-only | core |  | elastic-linear | 0.02 | 0.03 | 2 | 0.02 |
"""


@pytest.fixture
def results(tmp_path) -> Path:
    pages = {"alpha": ALPHA, "beta": BETA, "gamma": GAMMA}
    for name, text in pages.items():
        (tmp_path / "results" / name).mkdir(parents=True)
        (tmp_path / "results" / name / "README.md").write_text(text)
    (tmp_path / "results" / "campaign_spring_only").mkdir()
    (tmp_path / "results" / "campaign_spring_only" / "summary.md").write_text(CAMPAIGN)
    (tmp_path / "results" / "scratch").mkdir()  # no page: not a study
    (tmp_path / "results" / "scratch" / "x.csv").write_text("a\n1\n")
    (tmp_path / "studies").mkdir()
    (tmp_path / "studies" / "02_beta.py").write_text(BETA_SCRIPT)
    return tmp_path / "results"


def page_of(results) -> str:
    out = write_results_page(results)
    assert out == results / "README.md"
    return out.read_text()


def section(page: str, title: str) -> str:
    return page.split(f"## [{title}]")[1].split("\n## ")[0]


def test_every_study_and_the_campaign_linked_in_number_order(results):
    page = page_of(results)
    for name in ("alpha", "beta", "gamma"):
        assert f"]({name}/README.md)" in page
    assert "](campaign_spring_only/summary.md)" in page and "scratch" not in page
    headings = [line for line in page.splitlines() if line.startswith("## ")]
    assert [h.split("](")[0] for h in headings] == ["## [Study 00: gamma", "## [Study 01: alpha", "## [Study 02: beta", "## [Campaign spring_only"]


def test_met_and_missed_counted(results):
    page = page_of(results)
    # alpha: bullet met, bullet missed, arrow line 2 met + 1 missed, Target sentence met,
    # the two cases under "Not met" missed
    assert "| [Study 01: alpha](alpha/README.md) | 4 | 4 |" in page
    assert "| [Study 02: beta](beta/README.md) | 1 | 1 |" in page
    assert "| [Study 00: gamma](gamma/README.md) | – | – |" in page
    alpha = section(page, "Study 01: alpha")
    assert "**Against its targets: 4 met, 4 missed.**" in alpha
    assert "- **partly met** (2 of 3): **Forces within 5 %**" in alpha
    assert "- **missed**: case two: removes only 39 %." in alpha
    assert "- note: a remark without an outcome." in alpha
    assert "energy is larger" not in alpha  # outside the targets section
    assert "- met: Target >= 50x: **met (92x)**." in alpha  # the sentence, not the paragraph
    beta = section(page, "Study 02: beta")
    assert "| first | 0.87 % | met |" in beta and "| second | 2.4 % vs 0.2 % | **missed** |" in beta
    assert "| third | 0.1 | - |" in beta


def test_question_from_the_page_the_script_or_the_first_paragraph(results):
    page = page_of(results)
    assert "**Question.** Does alpha predict the record?" in section(page, "Study 01: alpha")
    assert "**Question.** Can beta emulate the spring?" in section(page, "Study 02: beta")
    gamma = section(page, "Study 00: gamma")
    assert "**Question.** Gamma's first paragraph asks whether gamma works." in gamma
    assert "No target on its page; key figures:" in gamma and "| a | 0.8 % | 1.6 % |" in gamma


def test_campaign_summary_and_mean_metrics(results):
    campaign = section(page_of(results), "Campaign spring_only")
    assert "Runs: 4 (4 ok, 0 failed, 0 pending)" in campaign
    assert "| stage | engine | solver | model | mean nrmse | runs |" in campaign


def test_line_limit_holds_for_a_study_with_many_outcomes(results):
    many = "# Study 09: many\n\n## Against the targets\n\n" + "".join(
        f"- case {i}: NRMSE {i} % — target < 5 % {'met' if i < 5 else '**missed**'}.\n" for i in range(600)
    )
    (results / "many").mkdir()
    (results / "many" / "README.md").write_text(many)
    page = page_of(results)
    assert len(page.splitlines()) <= MAX_LINES
    many_section = section(page, "Study 09: many")
    assert "**Against its targets: 5 met, 595 missed.**" in many_section  # counted, not only shown
    assert "more on the [study page](many/README.md)" in many_section


@pytest.mark.parametrize(
    "line, expected",
    [
        ("- x: 3 % — target < 5 % met.", (1, 0)),
        ("- x: 7 % — target < 5 % **missed**.", (0, 1)),
        ("Not met, or met only after a revision:", (0, 1)),
        ("claim within 5 % → a: met, b: NOT within 5 %, c: within 5 %", (2, 1)),
        ("the metric of the method", (0, 0)),
    ],
)
def test_count_outcomes(line, expected):
    assert count_outcomes(line) == expected


def test_campaign_screenshot_shown_when_present(results):
    assert "report.png" not in section(page_of(results), "Campaign spring_only")
    (results / "campaign_spring_only" / "report.png").write_bytes(b"png")
    assert "(campaign_spring_only/report.png)](campaign_spring_only/report.html)" in section(page_of(results), "Campaign spring_only")


def test_glance_shown_and_question_whole(results):
    page = (
        (results / "alpha" / "README.md")
        .read_text()
        .replace(
            "# Study 01: alpha\n",
            "# Study 01: alpha\n\n## At a glance\n\n- Validated: alpha.\n- Missing: a missed word that is no outcome.\n\nBody that follows.\n",
        )
    )
    (results / "alpha" / "README.md").write_text(page)
    alpha = section(page_of(results), "Study 01: alpha")
    assert "- **Validated:** alpha." in alpha and "- **How well:** 4 of 8 targets met" in alpha
    assert alpha.index("**How well:**") < alpha.index("**Missing:**")
    assert "**Against its targets: 4 met, 4 missed.**" in alpha  # the glance counted nothing


def test_two_studies_of_one_number_told_apart_and_ordered(results):
    for name, title in (("zeta", "Study 00b: zeta"), ("eta", "Study 00a: eta")):
        (results / name).mkdir()
        (results / name / "README.md").write_text(f"# {title}\n\nWhat {name} asks.\n")
    headings = [line.split("](")[0] for line in page_of(results).splitlines() if line.startswith("## ")]
    assert headings[:3] == ["## [Study 00: gamma", "## [Study 00a: eta", "## [Study 00b: zeta"]
