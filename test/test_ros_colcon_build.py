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

"""colcon build in a temporary workspace, the installed layout `ros2 run` uses, and a start."""

import os
import pathlib
import signal
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from mld_nav.nodes.probe import Probe, spin_until
from msg_adapters import status_from_msg
import pytest
import rclpy
import rclpy.duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSDurabilityPolicy, QoSProfile

pytestmark = [pytest.mark.ros, pytest.mark.slow]
ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = pathlib.Path(sys.executable).parent
NS = f'/h4c{os.getpid()}'  # our own topics, even if another test run shares the domain
EXECUTABLES = ('planner', 'managed_planner', 'sim_world', 'recorder', 'bringup', 'mld_nav')


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    ws = tmp_path_factory.mktemp('ws')
    env = dict(os.environ, PATH=f'{BIN}{os.pathsep}{os.environ.get("PATH", "")}')
    out = subprocess.run(['colcon', 'build', '--base-paths', str(ROOT), '--build-base',
                          str(ws / 'build'), '--install-base', str(ws / 'install')],
                         cwd=ws, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    prefix = ws / 'install' / 'mld_nav'
    # the install compiled the kernels into the installed package's numba cache
    cached = list((prefix / 'lib').glob('python3*/site-packages/mld_nav/mld/kernels/'
                                        '__pycache__/*.nbi'))
    assert len(cached) >= 30, out.stdout + out.stderr
    return prefix


def installed_env(prefix):
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    return dict(os.environ, AMENT_PREFIX_PATH=str(prefix), PYTHONPATH=str(site))


def resolve(prefix, exe):
    """Resolve `<exe>` as `ros2 run mld_nav <exe>` does: the prefix from the ament index."""
    code = ('from ament_index_python.packages import get_package_prefix; '
            'print(get_package_prefix("mld_nav"))')
    out = subprocess.run([sys.executable, '-c', code], env=installed_env(prefix),
                         capture_output=True, text=True, timeout=30, cwd='/')
    assert out.returncode == 0, out.stderr
    return pathlib.Path(out.stdout.strip()) / 'lib' / 'mld_nav' / exe


def test_installed_layout_is_what_ros2_run_resolves(install):
    assert (install / 'share/ament_index/resource_index/packages/mld_nav').is_file()
    assert (install / 'share/mld_nav/package.xml').is_file()
    assert (install / 'share/mld_nav/config/planner.yaml').is_file()
    for exe in EXECUTABLES:
        path = resolve(install, exe)
        assert path == install / 'lib' / 'mld_nav' / exe
        assert os.access(path, os.X_OK), path


def test_installed_planner_refuses_a_bad_parameter_file_clearly(install, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('planner:\n  ros__parameters:\n    max_vel_x: -1.0\n')
    out = subprocess.run([str(resolve(install, 'planner')), '--ros-args', '--params-file',
                          str(bad)], env=installed_env(install), capture_output=True,
                         text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 2
    assert 'max_vel_x' in out.stderr and 'Traceback' not in out.stderr
    out = subprocess.run([str(resolve(install, 'sim_world')), '--ros-args', '-p',
                          'scenario:=no_such_world'], env=installed_env(install),
                         capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert out.returncode == 2 and 'no_such_world' in out.stderr
    assert 'Traceback' not in out.stderr


def test_installed_planner_comes_up_and_says_a_last_zero_twist_on_ctrl_c(install, tmp_path):
    proc = subprocess.Popen([str(resolve(install, 'planner')), '--ros-args', '--params-file',
                             str(install / 'share/mld_nav/config/planner.yaml'),
                             '-r', f'__ns:={NS}'],
                            env=installed_env(install), cwd=tmp_path, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    rclpy.init()
    try:
        probe = Probe('colcon_probe', namespace=NS)
        ex = SingleThreadedExecutor()
        ex.add_node(probe)
        probe.collect(DiagnosticArray, 'planner_status',
                      QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL))
        cmds = probe.collect(Twist, 'cmd_vel')
        assert spin_until(ex, lambda: probe.got['planner_status'], timeout=60), \
            proc.stderr.read() if proc.poll() is not None else 'no status'
        assert status_from_msg(probe.got['planner_status'][0]).status is None  # idle
        assert probe.wait_matched(ex) and cmds == []
        proc.send_signal(signal.SIGINT)
        assert spin_until(ex, lambda: cmds, timeout=20)
        assert (cmds[-1].linear.x, cmds[-1].angular.z) == (0.0, 0.0)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 0 and 'Traceback' not in err
        probe.destroy_node()
    finally:
        if proc.poll() is None:
            proc.kill()
        rclpy.try_shutdown()


def test_installed_bringup_runs_a_scenario_and_its_status_says_success(install, tmp_path):
    exe = str(resolve(install, 'bringup'))
    out = subprocess.run([exe, '--scenario', 'convex_1', '--out', str(tmp_path / 'run'),
                          '--no-bag'], env=installed_env(install), capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    assert 'success: True' in out.stdout and (tmp_path / 'run' / 'metrics.json').is_file()
    assert (tmp_path / 'run' / 'trajectory.png').is_file()
    bad = subprocess.run([exe, '--scenario', 'no_such_world', '--out', str(tmp_path / 'x')],
                         env=installed_env(install), capture_output=True, text=True,
                         timeout=60, cwd=tmp_path)
    assert bad.returncode == 2 and 'no_such_world' in bad.stderr
    assert 'Traceback' not in bad.stderr


def test_installed_sim_world_waits_for_a_planner_and_stops_cleanly(install, tmp_path):
    proc = subprocess.Popen([str(resolve(install, 'sim_world')), '--ros-args', '-p',
                             'scenario:=convex_1', '-r', f'__ns:={NS}'],
                            env=installed_env(install), cwd=tmp_path, text=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        for line in proc.stderr:  # its last words in __init__: the world is built
            if 'convex_1 seed 0, lockstep' in line:
                break
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 0 and 'Traceback' not in err
    finally:
        if proc.poll() is None:
            proc.kill()


def test_installed_recorder_on_ctrl_c_keeps_what_it_recorded(install, tmp_path):
    out_dir = tmp_path / 'rec'
    proc = subprocess.Popen([str(resolve(install, 'recorder')), '--ros-args', '-p',
                             f'out_dir:={out_dir}', '-p', 'scenario:=ctrl_c', '-r',
                             f'__ns:={NS}'],
                            env=installed_env(install), cwd=tmp_path, text=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    rclpy.init()
    try:
        probe = Probe('colcon_probe_rec', namespace=NS)
        ex = SingleThreadedExecutor()
        ex.add_node(probe)
        pub = probe.publisher(Twist, 'cmd_vel')
        assert probe.wait_matched(ex, timeout=60)
        for line in proc.stderr:  # the recorder's last words in __init__
            if 'recording to' in line:
                break
        for _ in range(5):
            pub.publish(Twist())
        assert pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 0 and 'Traceback' not in err
        metrics = (out_dir / 'metrics.json').read_text()
        assert '"reason": "interrupted"' in metrics and '"scenario": "ctrl_c"' in metrics
        meta = (out_dir / 'bag' / 'metadata.yaml').read_text()
        assert f'name: {NS}/cmd_vel' in meta and 'message_count: 5' in meta
        probe.destroy_node()
    finally:
        if proc.poll() is None:
            proc.kill()
        rclpy.try_shutdown()


# -- launch files: `launch` is not installable here, so they run against stand-ins of its
# classes that record what they are given, and what they name is checked in the install

class _Sub:
    """LaunchConfiguration, or a list of text and those (a substitution)."""

    def __init__(self, name):
        self.name = name


class _Recorder:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def launch_stand_ins():
    import types
    mods = {name: types.ModuleType(name) for name in (
        'launch', 'launch.actions', 'launch.conditions', 'launch.substitutions', 'launch_ros',
        'launch_ros.actions')}
    mods['launch'].LaunchDescription = lambda actions: list(actions)
    mods['launch.actions'].DeclareLaunchArgument = type('Arg', (_Recorder,), {})
    mods['launch.conditions'].IfCondition = type('If', (_Recorder,), {})
    mods['launch.conditions'].UnlessCondition = type('Unless', (_Recorder,), {})
    mods['launch.substitutions'].LaunchConfiguration = _Sub
    mods['launch_ros.actions'].Node = type('Node', (_Recorder,), {})
    return mods


def resolve_value(value, defaults):
    if isinstance(value, _Sub):
        return resolve_value(defaults[value.name], defaults)
    if isinstance(value, list):
        return ''.join(str(resolve_value(v, defaults)) for v in value)
    return value


PLANNER_TOPICS = {'scan', 'odom', 'cmd_vel', 'goal_pose'}


@pytest.mark.parametrize('launch_file', ['robot.launch.py', 'simulation.launch.py'])
def test_installed_launch_files_name_what_the_install_has(install, launch_file, monkeypatch):
    import importlib.util
    path = install / 'share/mld_nav/launch' / launch_file
    assert path.is_file()
    for name, mod in launch_stand_ins().items():
        monkeypatch.setitem(sys.modules, name, mod)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(install))
    spec = importlib.util.spec_from_file_location('launch_under_test', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    actions = module.generate_launch_description()
    args = [a for a in actions if type(a).__name__ == 'Arg']
    nodes = [a for a in actions if type(a).__name__ == 'Node']
    defaults = {a.args[0]: a.kwargs.get('default_value', '') for a in args}
    choices = {a.args[0]: a.kwargs['choices'] for a in args if 'choices' in a.kwargs}
    assert nodes
    variants = [dict(defaults, profile=c) for c in choices.get('profile', [None])]
    for node in nodes:
        kw = node.kwargs
        assert kw['package'] == 'mld_nav'
        exe = install / 'lib/mld_nav' / kw['executable']
        assert os.access(exe, os.X_OK), exe
        for values in variants:
            for p in kw.get('parameters', []):
                if isinstance(p, dict):
                    continue
                params_file = pathlib.Path(resolve_value(p, values))
                assert params_file.is_file() and str(params_file).startswith(str(install))
                text = params_file.read_text()
                assert f'{kw["name"]}:' in text and 'ros__parameters:' in text
        for src, _ in kw.get('remappings', []):
            assert src in PLANNER_TOPICS, src


def test_installed_visualisation_configs_show_the_planner_topics(install):
    import json

    import yaml
    rviz = yaml.safe_load((install / 'share/mld_nav/config/rviz/mld_nav.rviz').read_text())
    manager = rviz['Visualization Manager']
    topics = {d['Topic']['Value'] for d in manager['Displays'] if 'Topic' in d}
    assert {'/scan', '/planner_markers', '/odom', '/goal_pose'} <= topics
    assert manager['Global Options']['Fixed Frame'] == 'odom'
    layout = json.loads((install / 'share/mld_nav/config/foxglove/mld_nav.json').read_text())
    panels = layout['configById']
    three_d = next(v for k, v in panels.items() if k.startswith('3D!'))
    assert {'/scan', '/planner_markers'} <= set(three_d['topics'])
    assert any(v.get('topicToRender') == '/planner_status' for v in panels.values())
