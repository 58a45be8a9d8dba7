"""The campaign report's tables: errors in % (as in its figures), wide tables in their own scroll box."""

import base64
import struct
import zlib

import pandas as pd

from exleaf.campaign.report import _html_table, _md_table, _page_height, in_percent


def test_errors_are_shown_in_percent_in_every_table():
    df = pd.DataFrame({"model": ["a"], "nrmse": [0.0233], "mean energy_error": [-0.25], "runs": [6], "k": [1.4e6]})
    shown = in_percent(df)
    assert list(shown.columns) == ["model", "nrmse [%]", "mean energy_error [%]", "runs", "k"]
    assert shown["nrmse [%]"].iloc[0] == 2.33 and shown["mean energy_error [%]"].iloc[0] == -25.0
    assert shown["k"].iloc[0] == 1.4e6 and df["nrmse"].iloc[0] == 0.0233  # the data are not touched
    assert "| a | 2.33 | -25 | 6 | 1.4e+06 |" in _md_table(df)
    page = _html_table(df, None)
    assert "nrmse [%]</th>" in page and ">2.33<" in page
    assert page.startswith('<div class="wide">')  # scrolls in its own box


def _png(width, height):
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))


def test_page_height_counts_the_figures_at_their_shown_size():
    img = '<img src="data:image/png;base64,{}">'.format
    one = _page_height(img(base64.b64encode(_png(1100, 500)).decode()), 1280)
    wide = _page_height(img(base64.b64encode(_png(2360, 1000)).decode()), 1280)  # scaled to the column
    assert 800 < one < 1100 and abs(wide - one) < 50
