"""Study pages (exleaf.studykit.pages): every figure of a study on its page with a caption, the
"At a glance" under the title, docstrings as plain Markdown; and the committed results obey it."""

import re
from pathlib import Path

import pytest

from exleaf.studykit.pages import MISSING_CAPTION, StudyOutput, caption_for, doc_markdown, figures_section, read_notes, study_notes

ROOT = Path(__file__).resolve().parents[2]
NOTES = """# Study 09: summary and figure captions

## At a glance

- Validated: the thing.
- Against: the reference,
  over two lines.
- Missing: nothing.

## Figures

- `loops_{spring}_{signal}.png`: The {spring} spring on {signal}: force [kN] against displacement [mm].
- `summary.png`: Everything at once.
"""


@pytest.fixture
def study(tmp_path):
    (tmp_path / "notes.md").write_text(NOTES)
    out = StudyOutput("demo", tmp_path / "demo")
    for name in ("loops_multi_leaf_outer.png", "summary.png"):
        (out.folder / name).write_bytes(b"png")
    return out, tmp_path / "notes.md"


def test_notes_give_the_glance_and_captions(study):
    glance, captions = read_notes(study[1])
    assert glance == ["Validated: the thing.", "Against: the reference, over two lines.", "Missing: nothing."]
    assert list(captions) == ["loops_{spring}_{signal}.png", "summary.png"]
    assert caption_for("loops_parabolic_signal1.png", captions) == (0, "The parabolic spring on signal1: force [kN] against displacement [mm].")
    assert caption_for("other.png", captions) is None


def test_every_png_is_on_the_page_with_its_caption(study):
    out, notes = study
    page = out.write_page("# Study 09: demo\n\nBody.\n", notes=notes).read_text()
    assert page.index("## At a glance") < page.index("Body.") < page.index("## Figures")
    assert "- **Validated:** the thing." in page
    assert "![loops_multi_leaf_outer.png](loops_multi_leaf_outer.png)" in page
    assert "(`loops_multi_leaf_outer.png`). The multi spring on leaf outer:" in page  # fields match shortest first
    assert "![summary.png](summary.png)" in page and "Everything at once." in page
    assert MISSING_CAPTION not in page


def test_a_png_without_a_caption_is_shown_and_flagged(study, capsys):
    out, notes = study
    (out.folder / "stray.png").write_bytes(b"png")
    lines, missing = figures_section(out.folder, read_notes(notes)[1])
    assert missing == ["stray.png"]
    page = out.write_page("# Study 09: demo\n", notes=notes).read_text()
    assert "![stray.png](stray.png)" in page and MISSING_CAPTION in page
    assert "stray.png has no caption" in capsys.readouterr().err


def test_docstring_sections_become_paragraphs_not_code_blocks():
    doc = """Study 09: demo.

Question
    Does ``x`` hold
    over two lines?

Method
    1. first step,
       continued.
    2. second step.
"""
    md = doc_markdown(doc)
    assert "**Question.** Does `x` hold over two lines?" in md
    assert "**Method.**\n1. first step, continued.\n2. second step." in md
    assert not re.search(r"^    \S", md, re.M)


def _study_folders():
    results = ROOT / "results"
    return sorted(p for p in results.iterdir() if (p / "README.md").is_file()) if results.is_dir() else []


def test_every_study_script_has_a_summary_with_a_glance():
    for script in sorted((ROOT / "studies").glob("[0-9][0-9]_*.py")):
        notes = study_notes(script)
        assert notes.is_file(), f"{script.name}: no {notes.relative_to(ROOT)}"
        glance, captions = read_notes(notes)
        assert [g.split(":")[0] for g in glance] == ["Validated", "Against", "Missing"], notes.name
        assert captions, f"{notes.name} names no figure"


def _scripts_by_folder():
    found = {}
    for script in sorted((ROOT / "studies").glob("[0-9][0-9]_*.py")):
        for name in re.findall(r'StudyOutput\("(\w+)"', script.read_text(encoding="utf-8")):
            found[name] = script
    return found


@pytest.mark.parametrize("folder", _study_folders(), ids=lambda p: p.name)
def test_every_committed_png_has_a_caption_in_its_study_summary(folder):
    script = _scripts_by_folder().get(folder.name)
    assert script is not None, f"results/{folder.name}: no study script writes it"
    captions = read_notes(study_notes(script))[1]
    stray = [png.name for png in sorted(folder.glob("*.png")) if caption_for(png.name, captions) is None]
    assert not stray, f"{study_notes(script).name} has no caption for {stray}"


@pytest.mark.parametrize("folder", _study_folders(), ids=lambda p: p.name)
def test_every_committed_png_is_on_its_page_with_a_caption(folder):
    page = (folder / "README.md").read_text(encoding="utf-8")
    for png in sorted(folder.glob("*.png")):
        assert f"]({png.name})" in page, f"results/{folder.name}/{png.name} is not shown on its page"
    assert MISSING_CAPTION not in page, f"results/{folder.name}/README.md shows a figure without a caption"
    assert not re.search(r"^    \S", page, re.M), f"results/{folder.name}/README.md has an indented (code) block"
