"""A minimal Foxglove WebSocket client for tests: reads the server's advertisements,
subscribes to channels and decodes their messages (protobuf from the advertised
FileDescriptorSet, or JSON), as the Foxglove app does."""

import base64
import json
import struct
import time

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from websockets.sync.client import connect

SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
MESSAGE_DATA = 0x01


class FoxgloveClient:
    def __init__(self, url: str, timeout: float = 10.0):
        self._connection = connect(url, subprotocols=SUBPROTOCOLS, open_timeout=timeout,
                                   max_size=None)
        self.ws = self._connection.__enter__()
        self.server_info = None
        self.channels = {}           # id -> advertised channel
        self._decoders = {}
        self._subscriptions = {}     # subscription id -> channel id

    def close(self):
        self._connection.__exit__(None, None, None)

    def _handle_text(self, text: str):
        op = json.loads(text)
        if op['op'] == 'serverInfo':
            self.server_info = op
        elif op['op'] == 'advertise':
            for channel in op['channels']:
                self.channels[channel['id']] = channel
        elif op['op'] == 'unadvertise':
            for cid in op['channelIds']:
                self.channels.pop(cid, None)

    def wait_for_topics(self, topics, timeout: float = 20.0) -> dict:
        """{topic: channel} once every topic is advertised."""
        deadline = time.monotonic() + timeout
        while True:
            by_topic = {c['topic']: c for c in self.channels.values()}
            if set(topics) <= set(by_topic):
                return by_topic
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f'advertised {sorted(by_topic)}, not all of {topics}')
            try:
                message = self.ws.recv(timeout=left)
            except TimeoutError:
                continue
            if isinstance(message, str):
                self._handle_text(message)

    def subscribe(self, channels):
        subs = []
        for channel in channels:
            sid = len(self._subscriptions) + 1
            self._subscriptions[sid] = channel['id']
            subs.append({'id': sid, 'channelId': channel['id']})
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))

    def decoder(self, channel):
        if channel['id'] not in self._decoders:
            if channel['encoding'] == 'json':
                self._decoders[channel['id']] = lambda data: json.loads(data)
            elif channel['encoding'] == 'protobuf':
                files = descriptor_pb2.FileDescriptorSet.FromString(
                    base64.b64decode(channel['schema']))
                pool = descriptor_pool.DescriptorPool()
                for proto in files.file:
                    pool.Add(proto)
                cls = message_factory.GetMessageClass(
                    pool.FindMessageTypeByName(channel['schemaName']))
                self._decoders[channel['id']] = cls.FromString
            else:
                raise ValueError(f"encoding {channel['encoding']} of {channel['topic']}")
        return self._decoders[channel['id']]

    def messages(self, seconds: float):
        """(topic, log_time_ns, decoded message) received during `seconds`."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            try:
                message = self.ws.recv(timeout=left)
            except TimeoutError:
                return
            if isinstance(message, str):
                self._handle_text(message)
                continue
            if message[0] != MESSAGE_DATA:
                continue
            sid, log_time = struct.unpack_from('<IQ', message, 1)
            channel = self.channels[self._subscriptions[sid]]
            yield channel['topic'], log_time, self.decoder(channel)(message[13:])
