"""Writing rosbag2 bags with rosbags, split into complete bags as they grow.

A recording is a folder of splits, `<root>/<root name>_<k>/`, each a complete rosbag2 bag
with its own metadata.yaml, closed when it reaches max_messages or max_bytes: a crash
loses at most the split being written, never an earlier one. With append=True a writer
continues a recording (after a crash, under a supervisor): its splits are numbered after
the existing ones, and a split that a crash left without its metadata.yaml is renamed
`<split>.unfinished` (set aside, never deleted) so that it is not taken for a bag.
"""

from __future__ import annotations

import pathlib

from rosbags.rosbag2 import StoragePlugin, Writer

STORAGE = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
BAG_VERSION = 8                 # what ROS 2 Jazzy's rosbag2 writes and reads
UNFINISHED = '.unfinished'      # suffix of a split set aside (no metadata: cut short)


class SplitBagWriter:
    def __init__(self, root, typestore, storage: str = 'mcap', max_messages: int = 0,
                 max_bytes: int = 0, append: bool = False):
        if storage not in STORAGE:
            raise ValueError(f"storage must be one of {sorted(STORAGE)}, got {storage!r}")
        self.root = pathlib.Path(root)
        self.earlier, self.set_aside = [], []
        if self.root.exists() and any(self.root.iterdir()):
            if not append:
                raise FileExistsError(f'{self.root} exists and is not empty; not overwriting '
                                      '(append continues a recording)')
            if (self.root / 'metadata.yaml').exists():
                raise FileExistsError(f'{self.root} is a single bag, not a folder of splits; '
                                      'cannot append to it')
            self.earlier, self.set_aside = self._continue()
        self.root.mkdir(parents=True, exist_ok=True)
        self.typestore, self.storage = typestore, storage
        self.max_messages, self.max_bytes = max_messages, max_bytes
        self.topics = {}                 # topic -> msgtype
        self.splits = []                 # split paths closed by this writer
        self._next = 1 + max((split_index(p) for p in self.earlier + self.set_aside),
                             default=-1)
        self.total = 0
        self._writer = None
        self._count = self._bytes = 0

    def add_topic(self, topic: str, msgtype: str):
        if topic in self.topics:
            return
        self.topics[topic] = msgtype
        if self._writer is not None:
            self._connections[topic] = self._writer.add_connection(
                topic, msgtype, typestore=self.typestore)

    def _continue(self) -> tuple[list[pathlib.Path], list[pathlib.Path]]:
        """The finished splits already here, and the unfinished ones, renamed."""
        earlier = split_paths(self.root)
        set_aside = [p for p in self.root.iterdir() if p.name.endswith(UNFINISHED)]
        for path in sorted(p for p in self.root.iterdir() if p.is_dir()
                           and p not in earlier and not p.name.endswith(UNFINISHED)):
            target = path.with_name(path.name + UNFINISHED)
            path.rename(target)
            set_aside.append(target)
        return earlier, set_aside

    def _open(self):
        path = self.root / f'{self.root.name}_{self._next}'
        self._next += 1
        self._writer = Writer(path, version=BAG_VERSION, storage_plugin=STORAGE[self.storage])
        self._writer.open()
        self._path = path
        self._connections = {t: self._writer.add_connection(t, m, typestore=self.typestore)
                             for t, m in self.topics.items()}
        self._count = self._bytes = 0

    def write(self, topic: str, timestamp_ns: int, data: bytes):
        if self._writer is None:
            self._open()
        self._writer.write(self._connections[topic], int(timestamp_ns), data)
        self._count += 1
        self._bytes += len(data)
        self.total += 1
        if (self.max_messages and self._count >= self.max_messages) or (
                self.max_bytes and self._bytes >= self.max_bytes):
            self.close_split()

    def close_split(self):
        if self._writer is not None:
            self._writer.close()          # writes metadata.yaml
            self.splits.append(self._path)
            self._writer = None

    def close(self):
        self.close_split()
        return list(self.splits)


def split_index(path) -> int:
    """k of a split named <root name>_<k> (or <root name>_<k>.unfinished); -1 if none."""
    tail = pathlib.Path(path).name.removesuffix(UNFINISHED).rsplit('_', 1)[-1]
    return int(tail) if tail.isdigit() else -1


def split_paths(root) -> list[pathlib.Path]:
    """The bags of a recording (or root itself if it is one bag), in order."""
    root = pathlib.Path(root)
    if (root / 'metadata.yaml').exists():
        return [root]
    bags = [p for p in root.iterdir() if (p / 'metadata.yaml').exists()]
    return sorted(bags, key=lambda p: max(split_index(p), 0))
