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
No words of the development process in the documentation, comments, docstrings or test names.

README.md and docs/ describe the software as it is; history belongs in CHANGELOG.md (by
version) and in commit messages. The words caught are those that narrate how the work was
organised: "session" (other than pytest's test session and its hooks), "last stop", "this
stop", "stop's", "two stops ago", an ordinal with "session" or "stop", and "sprint".
"""

import ast
import io
import pathlib
import re
import tokenize

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
CODE_DIRS = ('mld_nav', 'sim_world', 'msg_adapters', 'benchmarks', 'launch', 'test')
ORDINALS = (
    'first|second|third|fourth|fifth|sixth|seventh|eighth|ninth|tenth|eleventh|twelfth|'
    'thirteenth|fourteenth|fifteenth|sixteenth|seventeenth|eighteenth|nineteenth|twentieth|'
    r'last|previous|next|\d+(?:st|nd|rd|th)')
# 'this stop' is the noun only: 'commands older than this stop the robot' is the verb.
HISTORY = re.compile(
    r'\bsessions?\b|\bsprints?\b|\bstop\'s\b|\blast\s+stops?\b|'
    r'\b(?:one|two|three|four|five|\d+)\s+stops\s+ago\b|'
    r'\bthis\s+stop\b(?!\s+(?:the|a|an|it|them|its|all|any|every|when|if)\b)|'
    rf'\b(?:{ORDINALS})(?:\'s)?\s+(?:session|stop)s?\b',
    re.IGNORECASE)
# pytest's own senses of 'session' (the fixture scope, the hooks, a test run) and rmw_zenoh's
# (a Zenoh session, what a ROS 2 node opens to the router).
ALLOWED = re.compile(
    r'scope\s*=\s*[\'"]session[\'"]|\bsession(?:start|finish)\b|'
    r'\b(?:test|pytest)[ -]session\b|\bsession[ -](?:scoped?|fixtures?|wide)\b|'
    r'\bzenoh\s+sessions?\b',
    re.IGNORECASE)


def history_matches(text):
    """Return (offset, word) for each history word in `text`, pytest's 'session' aside."""
    cleaned = ALLOWED.sub(lambda m: ' ' * len(m.group(0)), text)
    return [(m.start(), ' '.join(m.group(0).split())) for m in HISTORY.finditer(cleaned)]


def history_words(text):
    """Return the history words in `text`."""
    return [word for _, word in history_matches(text)]


def markdown_hits(path):
    """Return (line, words) for each line of a Markdown file with history words."""
    hits = []
    for number, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1):
        words = history_words(line)
        if words:
            hits.append((number, words))
    return hits


def python_texts(source):
    """
    Yield (line, text) for each comment, string and test name of a Python source.

    Parameters
    ----------
    source : str
        The module's text.

    Yields
    ------
    tuple of (int, str)
        The line the text starts on and the text; test names have '_' read as ' '.

    """
    string_parts = {tokenize.STRING, getattr(tokenize, 'FSTRING_MIDDLE', tokenize.STRING)}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT or tok.type in string_parts:
            if tok.type == tokenize.STRING and ALLOWED.fullmatch(f'scope={tok.string}'):
                continue
            yield tok.start[0], tok.string
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            if node.name.lower().startswith('test'):
                yield node.lineno, node.name.replace('_', ' ')


def python_hits(path):
    """Return (line, words) for each line of a .py file with history words in its texts."""
    by_line = {}
    for first, text in python_texts(path.read_text(encoding='utf-8')):
        for offset, word in history_matches(text):
            by_line.setdefault(first + text.count('\n', 0, offset), []).append(word)
    return sorted(by_line.items())


def report(hits_by_file):
    """Format {path: [(line, words)]} as the file:line list shown on failure."""
    lines = []
    for path, hits in sorted(hits_by_file.items()):
        for number, words in hits:
            lines.append(f'{path}:{number}: {", ".join(words)}')
    return '\n'.join(lines)


def docs_files():
    """README.md and every Markdown page under docs/ (CHANGELOG.md is where history goes)."""
    return [ROOT / 'README.md', *sorted((ROOT / 'docs').rglob('*.md'))]


def code_files():
    """Every .py file of the package, adapters, benchmarks, launch and tests but this one."""
    files = [p for d in CODE_DIRS for p in sorted((ROOT / d).rglob('*.py'))]
    return [p for p in files if p != pathlib.Path(__file__).resolve()]


def test_readme_and_docs_have_no_history_words():
    hits = {p.relative_to(ROOT).as_posix(): markdown_hits(p) for p in docs_files()}
    hits = {p: h for p, h in hits.items() if h}
    assert not hits, 'history words in the documentation:\n' + report(hits)


def test_code_comments_docstrings_and_test_names_have_no_history_words():
    hits = {p.relative_to(ROOT).as_posix(): python_hits(p) for p in code_files()}
    hits = {p: h for p, h in hits.items() if h}
    assert not hits, 'history words in comments, strings or test names:\n' + report(hits)


@pytest.mark.parametrize('text', [
    'measured in the sixth session', "the last stop's planner", 'two stops ago',
    "this stop's runs", 'Before this stop, the tracker', 'the work of one sprint',
    'in the Seventeenth Session', 'the 12th session', 'since the sixteenth stop',
    'other sessions hold the core'])
def test_history_words_are_caught(text):
    assert history_words(text)


@pytest.mark.parametrize('text', [
    "@pytest.fixture(scope='session')", 'def pytest_sessionstart(config):',
    'a ROS_DOMAIN_ID per test session', 'each node opens a Zenoh session',
    'commands older than this stop the robot',
    'the robot stops at the goal', 'a stop sign', 'sprintf-like formatting'])
def test_ordinary_words_pass(text):
    assert not history_words(text)


def test_planted_words_are_found_with_their_lines(tmp_path):
    planted = tmp_path / 'planted.py'
    planted.write_text(
        '"""A module."""\n'
        '\n'
        'import pytest\n'
        '\n'
        '\n'
        "@pytest.fixture(scope='session')\n"
        'def world():\n'
        '    return 1  # tuned in the ninth session\n'
        '\n'
        '\n'
        'def test_as_at_the_last_stop():\n'
        '    """Same as two stops ago."""\n'
        "    assert f'{world} {1}' != 'session'\n",
        encoding='utf-8')
    hits = python_hits(planted)
    assert [number for number, _ in hits] == [8, 11, 12]
    assert 'planted.py:8: ninth session' in report({'planted.py': hits})
    page = tmp_path / 'page.md'
    page.write_text('# Title\n\nFine text.\n\nRows from the last stop.\n', encoding='utf-8')
    assert markdown_hits(page) == [(5, ['last stop'])]
