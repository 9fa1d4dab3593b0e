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

"""Damaged and killed bags, and every replay CLI error: one line, a defined exit status."""

import json
import struct
import zlib

from mld_nav.replay.cli import main as replay_main
from mld_nav.replay.integrity import check_bag
from mld_nav.replay.mcap_walk import check_mcap
from mld_nav.replay.reader import BagReader
from mld_nav.replay.synth import write_synthetic_bag
import pytest

GOAL = ['--goal', '-3', '0']


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """300 scans and odometry (one 0.75 MB chunk: rosbags' writer)."""
    return write_synthetic_bag(tmp_path_factory.mktemp('good') / 'bag', 300, beams=360)


def damaged_copy(bag, tmp_path, edit):
    out = tmp_path / 'damaged'
    out.mkdir()
    data = bytearray(next(bag.glob('*.mcap')).read_bytes())
    edit(data)
    (out / 'damaged.mcap').write_bytes(bytes(data))
    return out


def run(args, capsys):
    status = replay_main([str(a) for a in args])
    return status, capsys.readouterr().err


@pytest.mark.parametrize('zeros', [4096, 65536])
def test_zeros_mid_file_are_detected_counted_and_exit_1_unless_recover(bag, tmp_path, capsys,
                                                                       zeros):
    def wipe(data):
        mid = len(data) // 2
        data[mid:mid + zeros] = bytes(zeros)
    damaged = damaged_copy(bag, tmp_path, wipe)
    ig = check_mcap(next(damaged.glob('*.mcap')))
    assert ig.damaged and ig.record_errors >= 1 and ig.missing > 0 and ig.complete
    status, err = run([damaged, '--out', tmp_path / 'plain', '--no-bag', '--no-picture', *GOAL],
                      capsys)
    assert status in (1, 2) and 'damaged' in err and 'Traceback' not in err
    if status == 1:  # rosbags read past the damage: the outputs say what is missing
        summary = json.loads((tmp_path / 'plain' / 'summary.json').read_text())
        assert summary['bag_integrity']['damaged']
    status, err = run([damaged, '--recover', '--out', tmp_path / 'rec', '--no-bag',
                       '--no-picture', *GOAL], capsys)
    assert status == 0 and 'read around it' in err
    summary = json.loads((tmp_path / 'rec' / 'summary.json').read_text())
    files = summary['bag_integrity']['files']
    assert files[0]['missing_messages'] == ig.missing
    lost_scans = -(-ig.missing // 4)  # scan, odometry, command, clock per step at most
    assert 300 - lost_scans - 1 <= summary['steps'] < 300  # what follows the damage is read


def test_a_crc_mismatch_is_counted(bag, tmp_path):
    def corrupt(data):
        at = 8 + 9 + struct.unpack_from('<Q', data, 9)[0]  # the first chunk, after the header
        assert data[at] == 0x06
        start = at + 9 + 28 + 4 + 8  # chunk header with compression '' -> the records
        size = struct.unpack_from('<Q', data, at + 9 + 16)[0]
        struct.pack_into('<I', data, at + 9 + 24, zlib.crc32(data[start:start + size]))
        data[start + size // 2] ^= 0xFF
    damaged = damaged_copy(bag, tmp_path, corrupt)
    ig = check_bag(damaged)
    assert ig.damaged and ig.files[0]['crc_errors'] == 1 and 'CRC' in ig.describe()


def test_recover_reads_a_bag_cut_at_ten_percent(bag, tmp_path, capsys):
    damaged = damaged_copy(bag, tmp_path, lambda d: d.__delitem__(slice(len(d) // 10, None)))
    with BagReader(damaged, recover=True) as reader:
        assert set(reader.roles) >= {'scan', 'odom'}
    status, err = run([damaged, '--recover', '--out', tmp_path / 'out', '--no-bag',
                       '--no-picture', *GOAL], capsys)
    summary = json.loads((tmp_path / 'out' / 'summary.json').read_text())
    assert status == 0 and 20 < summary['steps'] < 40  # a tenth of the 300


def test_reindex_makes_a_killed_bag_whole(bag, tmp_path, capsys):
    killed = damaged_copy(bag, tmp_path, lambda d: d.__delitem__(slice(len(d) * 6 // 10, None)))
    with BagReader(killed, recover=True) as reader:
        expected = sum(1 for _ in reader.messages())
    assert replay_main(['reindex', str(killed)]) == 0
    assert 'original kept as damaged.mcap.orig' in capsys.readouterr().out
    assert (killed / 'metadata.yaml').exists()
    with BagReader(killed) as reader:  # rosbags now opens it, no --recover
        assert reader.message_count == expected == sum(1 for _ in reader.messages())
    assert not check_bag(killed).damaged
    assert replay_main(['reindex', str(killed)]) == 0  # whole now: nothing to do
    assert 'nothing to do' in capsys.readouterr().out


@pytest.mark.parametrize('args, message', [
    (['--out', '{file}'], 'exists and is not a directory'),
    (['--planner', 'os:system'], "unknown planner 'os:system'"),
    (['--goal', 'nan', 'nan'], "must be finite, got 'nan'"),
    (['--goal', '1'], 'expected 2 arguments'),
    (['--footprint-side', '-1'], "must be > 0, got '-1'"),
    (['--frobnicate'], 'unrecognized arguments'),
    (['--param', 'noequals'], 'expected NAME=VALUE'),
    (['--param', 'no_such_field=1'], "planner 'mld' with parameters"),
    (['--scenario', 'no_such_world'], 'no such scenario'),
])
def test_cli_errors_are_one_line_and_exit_2(bag, tmp_path, capsys, args, message):
    existing = tmp_path / 'a_file'
    existing.write_text('x')
    args = [a.format(file=existing) for a in args]
    status, err = run([bag, *args, '--no-bag', '--no-picture'], capsys)
    assert status == 2 and message in err
    assert len(err.strip().splitlines()) == 1 and 'Traceback' not in err


@pytest.mark.parametrize('argv, message', [
    (['metrics', '{bag}', '--goal', 'inf', '0'], 'must be finite'),
    (['reindex', '{tmp}'], 'one .mcap file'),
    (['publish', '{bag}', '--rate', '0'], "must be > 0, got '0'"),
    (['run'], 'the following arguments are required: bag'),
])
def test_subcommand_errors_are_one_line_and_exit_2(bag, tmp_path, capsys, argv, message):
    status, err = run([a.format(bag=bag, tmp=tmp_path) for a in argv], capsys)
    assert status == 2 and message in err and len(err.strip().splitlines()) == 1
