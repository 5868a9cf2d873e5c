"""The rosbags typestore for our bags: ROS 2 Jazzy's standard messages plus rl_nav_msgs,
registered from the package's own .msg files (one source of truth with rosidl)."""

from __future__ import annotations

import pathlib

from rosbags.typesys import Stores, get_types_from_msg, get_typestore


def msg_dir() -> pathlib.Path:
    """rl_nav_msgs' installed msg/ folder, else the source tree's."""
    try:
        from ament_index_python.packages import get_package_share_directory
        share = pathlib.Path(get_package_share_directory('rl_nav_msgs')) / 'msg'
        if share.is_dir():
            return share
    except Exception:   # not installed through ament
        pass
    return pathlib.Path(__file__).resolve().parents[2] / 'rl_nav_msgs' / 'msg'


def make_typestore():
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(msg_dir().glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'rl_nav_msgs/msg/{path.stem}'))
    store.register(types)
    return store
