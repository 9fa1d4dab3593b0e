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
Whether a bag is damaged: the integrity check of its storage files.

Every storage file checked on its own: an MCAP walked record by record (`mcap_walk.check_mcap`:
CRCs, record framing, message counts against the summary), a sqlite3 database by `PRAGMA
quick_check`. The replay reports the result in `summary.json` and exits non-zero for a damaged bag
unless `--recover` is given.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import sqlite3

from mld_nav.replay.mcap_walk import check_mcap

__all__ = ['BagIntegrity', 'check_bag']


@dataclass(frozen=True)
class BagIntegrity:
    """The reports of a bag's storage files (JSON-ready dicts)."""

    files: tuple[dict, ...]
    lines: tuple[str, ...]  # one per damaged file

    @property
    def damaged(self) -> bool:
        """Tell whether some file has CRC or record errors, missing messages or a failed check."""
        return any(f['damaged'] for f in self.files)

    def summary(self) -> dict:
        """For summary.json."""
        return {'damaged': self.damaged, 'files': list(self.files)}

    def describe(self) -> str:
        """One line for the console."""
        return '; '.join(self.lines) if self.lines else 'intact'


def _check_sqlite(path: Path) -> tuple[dict, str]:
    try:
        with sqlite3.connect(f'file:{path}?mode=ro', uri=True) as db:
            rows = [r[0] for r in db.execute('PRAGMA quick_check').fetchall()]
    except sqlite3.DatabaseError as exc:
        rows = [str(exc)]
    damaged = rows != ['ok']
    report = {'file': str(path), 'damaged': damaged, 'problems': rows[:10] if damaged else []}
    return report, f'{path}: {rows[0]}' if damaged else ''


def check_bag(path: str | Path) -> BagIntegrity:
    """Check the storage files of a bag (a rosbag2 directory or one .mcap / .db3 file)."""
    p = Path(path)
    files = [p] if p.is_file() else sorted(f for f in p.iterdir()
                                           if f.suffix in ('.mcap', '.db3'))
    reports, lines = [], []
    for f in files:
        if f.suffix == '.db3':
            report, line = _check_sqlite(f)
        else:
            ig = check_mcap(f)
            report, line = ig.summary(), ig.describe() if ig.damaged else ''
        reports.append(report)
        if line:
            lines.append(line)
    return BagIntegrity(tuple(reports), tuple(lines))
