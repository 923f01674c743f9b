"""``aita bag recover``: salvage the bag of a recorder that was killed before it closed it."""
from __future__ import annotations

import argparse
from pathlib import Path

from aita_tools.errors import UserError


def bag_recover(args: argparse.Namespace) -> int:
    """Salvage a bag cut short (recorder SIGKILLed: no metadata.yaml, no MCAP summary): stream the
    .mcap's complete records and write them into a new, complete rosbag2 folder."""
    from mcap.exceptions import McapError
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader
    from rosbags.rosbag2 import StoragePlugin, Writer

    from aita_sim.recording.bag import BAG_FORMAT, BAG_FORMAT_KEY, offered_qos, set_ros_distro, typestore

    folder = Path(args.bag)
    if (folder / "bag").is_dir():
        folder = folder / "bag"
    files = sorted(folder.glob("*.mcap"))
    if not files:
        raise UserError(f"{args.bag}: no .mcap file to recover")
    out = Path(args.out) if args.out else folder.with_name(folder.name + "-recovered")
    if out.exists():
        raise UserError(f"{out} already exists: choose another --out")
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    messages: list[tuple[int, int, bytes]] = []
    cut = None
    with files[0].open("rb") as stream:
        try:
            for record in StreamReader(stream, skip_magic=False, emit_chunks=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    channels[record.id] = (record.topic, schemas.get(record.schema_id, ""))
                elif isinstance(record, Message):
                    messages.append((record.channel_id, record.log_time, bytes(record.data)))
        except (McapError, EOFError, ValueError, OSError) as error:
            cut = f"{type(error).__name__}: {error}"
    if not messages:
        raise UserError(f"{files[0]}: nothing recoverable (the recorder died before its first chunk was written)")
    store = typestore()
    writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP)
    # The cut bag was written by this version's recorder: its messages are today's layout.
    writer.set_custom_data(BAG_FORMAT_KEY, BAG_FORMAT)
    with writer:
        connections = {cid: writer.add_connection(topic, msgtype, typestore=store,
                                                  offered_qos_profiles=[offered_qos(topic)])
                       for cid, (topic, msgtype) in channels.items()}
        for cid, stamp, data in sorted(messages, key=lambda m: m[1]):
            writer.write(connections[cid], stamp, data)
    set_ros_distro(out)
    print(f"recovered {len(messages)} messages on {len(channels)} topics into {out}"
          + (f" (the file ends in a cut record: {cut})" if cut else ""))
    return 0
