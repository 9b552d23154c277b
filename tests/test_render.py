"""Report pages: the inline Markdown of texts and table cells becomes HTML, escaped."""

from __future__ import annotations

import pandas as pd

from validation.reporting.render import Section, html_page, inline_html, markdown

PNG = b"\x89PNG\r\n\x1a\n"


def test_table_cells_render_their_markdown_and_escape_the_rest():
    table = pd.DataFrame({"model": ["`rsm`", "**bold** & *it*"], "link": ["[`a.csv`](a.csv)", "x < y"]})
    page = html_page([Section("T", "", table)], {}, {})
    assert "<td><code>rsm</code></td>" in page and "<td><b>bold</b> &amp; <i>it</i></td>" in page
    assert '<td><a href="a.csv"><code>a.csv</code></a></td>' in page and "<td>x &lt; y</td>" in page


def test_a_link_target_is_escaped_once():
    assert inline_html('[r](a.csv?x=1&y="2")') == '<a href="a.csv?x=1&amp;y=&quot;2&quot;">r</a>'


def test_an_image_has_its_alt_text_in_both_forms_and_the_file_name_without_one():
    sections = [Section("T", image="a.png", alt='η against t [s], the "peak"'), Section("", image="b.png")]
    page = html_page(sections, {"a.png": PNG, "b.png": PNG}, {})
    assert '<img alt="η against t [s], the &quot;peak&quot;" src="data:image/png;base64,' in page
    assert '<img alt="b.png" src=' in page
    text = markdown(sections, {})
    assert '![η against t \\[s\\], the "peak"](a.png)' in text and "![b.png](b.png)" in text
