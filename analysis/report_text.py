"""Text of the HTML report: inline code, math and file stems made readable, offline.

The report opens from disk with no network, so it cannot load MathJax from the web; instead the
notebooks' LaTeX (``$a_R^t = \\mathcal{P}(l_i^j, l_i^{j+1}, t)$``) is rewritten to HTML with
Unicode symbols, subscripts and superscripts before nbconvert renders the notebook. The
figure map's Markdown (``\\`figures/x.png\\```) becomes escaped ``<code>``, and a video's file stem
(``landmark_video_strategy2``) a label ("Landmark video, strategy 2").
"""

from __future__ import annotations

import html
import re

from markupsafe import Markup

__all__ = ["inline_code", "latex_to_html", "markdown_math_to_html", "readable_label"]

_CODE_SPAN = re.compile(r"`([^`]+)`")
_FENCE_OR_CODE = re.compile(r"(```.*?```|~~~.*?~~~|`[^`\n]+`)", re.S)
_MATH = re.compile(r"\$\$(.+?)\$\$|\$([^$\n]+?)\$", re.S)
_STRATEGY = re.compile(r"_?strategy_?(\d+)$")

SYMBOLS = {
    "alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "varepsilon": "ε",
    "zeta": "ζ", "eta": "η", "theta": "θ", "kappa": "κ", "lambda": "λ", "mu": "μ", "nu": "ν",
    "xi": "ξ", "pi": "π", "rho": "ρ", "sigma": "σ", "tau": "τ", "phi": "φ", "varphi": "φ",
    "chi": "χ", "psi": "ψ", "omega": "ω", "Gamma": "Γ", "Delta": "Δ", "Theta": "Θ",
    "Lambda": "Λ", "Pi": "Π", "Sigma": "Σ", "Phi": "Φ", "Psi": "Ψ", "Omega": "Ω",
    "cdot": "·", "times": "×", "mid": "|", "propto": "∝", "le": "≤", "leq": "≤", "ge": "≥",
    "geq": "≥", "ne": "≠", "neq": "≠", "approx": "≈", "sim": "∼", "in": "∈", "notin": "∉",
    "sum": "∑", "prod": "∏", "infty": "∞", "to": "→", "rightarrow": "→", "leftarrow": "←",
    "ldots": "…", "dots": "…", "cdots": "⋯", "pm": "±", "forall": "∀", "exists": "∃",
    "partial": "∂", "nabla": "∇", "cup": "∪", "cap": "∩", "subset": "⊂", "emptyset": "∅",
    "log": "log", "exp": "exp", "max": "max", "min": "min", "arg": "arg",
    ",": "\u2009", ";": "\u2005", ":": "\u2005", "!": "", " ": " ", "quad": "\u2003",
    "qquad": "\u2003\u2003", "{": "{", "}": "}", "%": "%", "$": "$", "_": "_", "&": "&",
}  # fmt: skip
"""LaTeX commands and the text they become."""
_TEXT_COMMANDS = {"mathrm", "text", "mathbf", "mathit", "operatorname", "textrm", "mathsf", "bm"}
_MARKDOWN_SPECIAL = {c: f"&#{ord(c)};" for c in "*_`[]\\<>&$#|~"}


def inline_code(text: str) -> Markup:
    """Markdown text with ``\\`code\\``` spans as HTML: escaped, the spans in ``<code>``."""
    parts = []
    last = 0
    for match in _CODE_SPAN.finditer(text):
        parts.append(html.escape(text[last : match.start()]))
        parts.append(f"<code>{html.escape(match[1])}</code>")
        last = match.end()
    parts.append(html.escape(text[last:]))
    return Markup("".join(parts))


def _group(source: str, i: int) -> tuple[str, int]:
    """The argument at ``source[i]``: a braced group or one character; and the index after it."""
    while i < len(source) and source[i] == " ":
        i += 1
    if i >= len(source):
        return "", i
    if source[i] == "{":
        depth, j = 1, i + 1
        while j < len(source) and depth:
            depth += {"{": 1, "}": -1}.get(source[j], 0)
            j += 1
        return source[i + 1 : j - 1], j
    if source[i] == "\\":
        match = re.match(r"\\([A-Za-z]+|.)", source[i:])
        end = i + (match.end() if match else 1)
        return source[i:end], end
    return source[i], i + 1


def _convert(source: str) -> str:
    out: list[str] = []
    i = 0
    while i < len(source):
        char = source[i]
        if char == "\\":
            match = re.match(r"\\([A-Za-z]+|.)", source[i:])
            name = match[1] if match else ""
            i += match.end() if match else 1
            if name in _TEXT_COMMANDS:
                arg, i = _group(source, i)
                out.append(f'<span class="math-text">{_convert(arg)}</span>')
            elif name == "mathcal" or name == "mathbb" or name == "mathscr":
                arg, i = _group(source, i)
                out.append(_convert(arg))
            elif name == "frac":
                top, i = _group(source, i)
                bottom, i = _group(source, i)
                out.append(f"({_convert(top)})/({_convert(bottom)})")
            elif name in ("hat", "bar", "tilde", "vec"):
                arg, i = _group(source, i)
                mark = {"hat": "\u0302", "bar": "\u0304", "tilde": "\u0303", "vec": "\u20d7"}
                out.append(_convert(arg) + mark[name])
            elif name in ("left", "right", "big", "Big", "bigl", "bigr"):
                continue
            else:
                out.append(html.escape(SYMBOLS.get(name, name)))
        elif char in "_^":
            arg, i = _group(source, i + 1)
            tag = "sub" if char == "_" else "sup"
            out.append(f"<{tag}>{_convert(arg)}</{tag}>")
        elif char in "{}":
            i += 1
        else:
            out.append(_MARKDOWN_SPECIAL.get(char, char))
            i += 1
    return "".join(out)


def latex_to_html(source: str) -> str:
    """LaTeX math (without its ``$``) as inline HTML: symbols in Unicode, ``_``/``^`` as
    ``<sub>``/``<sup>``; no character in it that Markdown would read as markup.

    Examples
    --------
    >>> latex_to_html(r"l_i^{j+1}")
    '<span class="math">l<sub>i</sub><sup>j+1</sup></span>'
    """
    return f'<span class="math">{_convert(source.strip())}</span>'


def markdown_math_to_html(markdown: str) -> str:
    """Markdown with every ``$...$`` and ``$$...$$`` outside code rewritten by
    :func:`latex_to_html` (a ``$$`` block in its own ``<div>``)."""

    def math(match: re.Match[str]) -> str:
        if match[1] is not None:
            return f'<div class="math-block">{latex_to_html(match[1])}</div>'
        return latex_to_html(match[2])

    pieces = _FENCE_OR_CODE.split(markdown)
    return "".join(
        piece if index % 2 else _MATH.sub(math, piece) for index, piece in enumerate(pieces)
    )


def readable_label(stem: str) -> str:
    """A file stem as words: ``landmark_video_strategy2`` -> "Landmark video, strategy 2"."""
    match = _STRATEGY.search(stem)
    words = stem[: match.start()] if match else stem
    words = re.sub(r"[_\-]+", " ", words).strip()
    words = words[:1].upper() + words[1:]
    if match:
        return f"{words}, strategy {match[1]}" if words else f"Strategy {match[1]}"
    return words or stem
