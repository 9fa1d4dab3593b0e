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

"""
ament_copyright's rule for Python files, applied with its configuration.

ament_copyright is not on PyPI. Its rule, for every .py file: the leading comment block (after
a shebang line, if any) holds a copyright notice `Copyright <year> <holder>` and the licence
header of the declared licence, here Apache-2.0, word for word.
"""

import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PATHS = ['mld_nav', 'sim_world', 'msg_adapters', 'test', 'benchmarks', 'launch', 'setup.py']

APACHE2_HEADER = """\
Licensed under the Apache License, Version 2.0 (the "License");
you may not use this file except in compliance with the License.
You may obtain a copy of the License at

    http://www.apache.org/licenses/LICENSE-2.0

Unless required by applicable law or agreed to in writing, software
distributed under the License is distributed on an "AS IS" BASIS,
WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
See the License for the specific language governing permissions and
limitations under the License."""

# a flake8 noqa may follow the notice on its line (flake8-builtins reports module names there)
NOTICE = re.compile(r'^Copyright (\d{4})(-\d{4})? (\S.*?)(\s+# noqa(:.*)?)?$')


def leading_comment(text: str) -> list[str]:
    """Return the lines of a file's leading comment block, without the '#' and one space."""
    lines = text.splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    block = []
    for line in lines:
        if not line.startswith('#'):
            break
        block.append(line[2:] if line.startswith('# ') else line[1:])
    return block


def problems(path: pathlib.Path) -> list[str]:
    """Return what a Python file lacks of the notice and the licence header (empty: nothing)."""
    block = leading_comment(path.read_text(encoding='utf-8'))
    notice = [i for i, line in enumerate(block) if NOTICE.match(line)]
    if not notice:
        return ['no copyright notice']
    after = '\n'.join(block[notice[0] + 1:]).strip('\n')
    if not after.startswith(APACHE2_HEADER):
        return ['no Apache-2.0 licence header after the copyright notice']
    return []


def python_files(root: pathlib.Path, paths) -> list[pathlib.Path]:
    """Return the .py files under `paths` (files or directories), caches left out."""
    files = []
    for p in paths:
        top = root / p
        found = [top] if top.is_file() else sorted(top.rglob('*.py'))
        files += [f for f in found if '__pycache__' not in f.parts]
    return files


def offending(root: pathlib.Path, paths) -> list[str]:
    """Return 'path: problem' for each file under `paths` that breaks the rule."""
    return [f'{f.relative_to(root)}: {why}' for f in python_files(root, paths)
            for why in problems(f)]


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    bad = offending(ROOT, PATHS)
    assert bad == [], f'{len(bad)} files without the copyright notice and licence:\n' + \
        '\n'.join(bad)


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_rule_flags_a_file_without_the_header(tmp_path):
    header = '\n'.join(f'# {line}'.rstrip() for line in
                       ['Copyright 2026 mld_nav maintainers', ''] + APACHE2_HEADER.splitlines())
    (tmp_path / 'bare.py').write_text('"""A module without a header."""\n')
    (tmp_path / 'notice_only.py').write_text('# Copyright 2026 someone\n\nx = 1\n')
    (tmp_path / 'good.py').write_text(f'#!/usr/bin/env python3\n{header}\n\n"""Fine."""\n')
    (tmp_path / 'altered.py').write_text(header.replace('Version 2.0', 'Version 3.0') + '\n')
    assert offending(tmp_path, ['.']) == [
        'altered.py: no Apache-2.0 licence header after the copyright notice',
        'bare.py: no copyright notice',
        'notice_only.py: no Apache-2.0 licence header after the copyright notice',
    ]
