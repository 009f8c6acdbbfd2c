"""The report's text helpers: inline code, LaTeX as HTML, readable labels."""

from __future__ import annotations

import html

import pytest

from analysis.report_text import (
    inline_code,
    latex_to_html,
    markdown_math_to_html,
    readable_label,
)


def test_inline_code_escapes_text_and_code():
    out = str(inline_code("see `a<b>.png` & <i>`x`"))
    assert out == "see <code>a&lt;b&gt;.png</code> &amp; &lt;i&gt;<code>x</code>"
    assert "`" not in out


def test_latex_becomes_sub_and_superscripts_and_symbols():
    out = latex_to_html(r"b'(i) \propto p(a_H \mid s_H; l_i)\, b(i)")
    assert "<sub>H</sub>" in out and "∝" in out and "|" in out and "\\" not in out
    assert latex_to_html(r"\frac{1}{k}") == '<span class="math">(1)/(k)</span>'
    assert latex_to_html(r"\mathrm{ARI} \le 1").count("math-text") == 1
    text = html.unescape(latex_to_html("a * b_{*}"))  # nothing left for Markdown to read
    assert "*" in text and "*" not in latex_to_html("a * b_{*}")


@pytest.mark.parametrize(
    ("markdown", "kept"),
    [("`$HOME` and $x$", "`$HOME`"), ("```\n$a$\n```\n$y$", "```\n$a$\n```")],
)
def test_math_outside_code_only(markdown, kept):
    out = markdown_math_to_html(markdown)
    assert kept in out and out.count('class="math"') == 1


@pytest.mark.parametrize(
    ("stem", "label"),
    [
        ("landmark_video_strategy2", "Landmark video, strategy 2"),
        ("video_strategy_10", "Video, strategy 10"),
        ("strategy3", "Strategy 3"),
        ("belief_over_time", "Belief over time"),
    ],
)
def test_readable_label(stem, label):
    assert readable_label(stem) == label
