# Copyright 2026 mld_nav maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Every relative link in README.md, CHANGELOG.md and docs/ points at a file in the repository."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
LINK = re.compile(r'!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
EXTERNAL = re.compile(r'^(?:[a-z][a-z0-9+.-]*:|#)', re.IGNORECASE)
OUTSIDE = re.compile(r'(?:^|[\s`(])(?:\.\./shared/|/work/)')


def pages():
    """Return the Markdown pages a user reads."""
    return [ROOT / 'README.md', ROOT / 'CHANGELOG.md', *sorted((ROOT / 'docs').rglob('*.md'))]


def broken_links(page, root=ROOT):
    """Return (line, target) for each relative link of `page` whose target does not exist."""
    broken = []
    for number, line in enumerate(page.read_text(encoding='utf-8').splitlines(), 1):
        for target in LINK.findall(line):
            if EXTERNAL.match(target):
                continue
            path = (page.parent / target.split('#', 1)[0]).resolve()
            if not path.exists() or root not in (path, *path.parents):
                broken.append((number, target))
    return broken


def test_every_relative_link_points_at_a_file_in_the_repository():
    broken = [f'{p.relative_to(ROOT)}:{n}: {t}' for p in pages() for n, t in broken_links(p)]
    assert not broken, 'broken links:\n' + '\n'.join(broken)


def test_no_page_points_outside_the_repository():
    outside = [f'{p.relative_to(ROOT)}:{n}' for p in pages()
               for n, line in enumerate(p.read_text(encoding='utf-8').splitlines(), 1)
               if OUTSIDE.search(line)]
    assert not outside, 'pointers outside the repository:\n' + '\n'.join(outside)


def test_a_broken_or_outside_link_is_reported_with_its_line(tmp_path):
    repo = tmp_path / 'repo'
    repo.mkdir()
    (repo / 'there.md').write_text('x\n', encoding='utf-8')
    (tmp_path / 'outside.md').write_text('x\n', encoding='utf-8')
    page = repo / 'page.md'
    page.write_text('[ok](there.md#top) [web](https://ros.org) [anchor](#a)\n'
                    '![missing](figures/none.png)\n'
                    'see [the notes](../outside.md)\n', encoding='utf-8')
    assert broken_links(page, repo.resolve()) == [(2, 'figures/none.png'), (3, '../outside.md')]
