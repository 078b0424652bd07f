#!/usr/bin/env python3
"""Independent ULog topic reader (standard library only), used once to write the reference
samples tests/data/capture/ulog_small_*.jsonl that the imu-capture --topic dump is checked
against. It follows PX4's "ULog File Format" document and pyulog's core.py conventions: field
names flattened as pyulog does (nested "a.b", arrays "x[0]"), fields named _padding* left out
and char arrays as one string (as pyulog's ulog2csv). pyulog itself is not installable here (no PyPI access).

usage: ulog_topic_reference.py LOG TOPIC [MAX_SAMPLES]  > samples.jsonl
Each line: {"topic":..., "multi_id":..., <field>: value, ...}; float32 values widened to double
(Python's repr), NaN and infinite values left out."""
import json
import struct
import sys

BASIC = {'int8_t': 'b', 'uint8_t': 'B', 'int16_t': 'h', 'uint16_t': 'H', 'int32_t': 'i',
         'uint32_t': 'I', 'int64_t': 'q', 'uint64_t': 'Q', 'float': 'f', 'double': 'd',
         'bool': '?', 'char': 'c'}


def flatten(formats, type_name, prefix, out):
    for ftype, count, name in formats[type_name]:
        for i in range(count):
            n = prefix + name + (f'[{i}]' if count > 1 else '')
            if ftype in BASIC:
                out.append((n, BASIC[ftype]))
            else:
                flatten(formats, ftype, n + '.', out)


def main():
    path, topic = sys.argv[1], sys.argv[2]
    limit = int(sys.argv[3]) if len(sys.argv) > 3 else None
    data = open(path, 'rb').read()
    assert data[:7] == b'ULog\x01\x12\x35'
    pos = 16
    formats = {}
    subs = {}
    written = 0
    while pos + 3 <= len(data):
        size, mtype = struct.unpack_from('<HB', data, pos)
        body = data[pos + 3:pos + 3 + size]
        pos += 3 + size
        if len(body) < size:
            break
        if mtype == ord('F'):
            text = body.decode('ascii')
            name, fields = text.split(':', 1)
            items = []
            for item in fields.split(';'):
                if not item:
                    continue
                ftype, fname = item.split(' ')
                count = 1
                if '[' in ftype:
                    ftype, c = ftype[:-1].split('[')
                    count = int(c)
                items.append((ftype, count, fname))
            formats[name] = items
        elif mtype == ord('A'):
            multi, msg_id = struct.unpack_from('<BH', body, 0)
            name = body[3:].decode('ascii')
            if name != topic:
                continue
            flat = []
            flatten(formats, name, '', flat)
            subs[msg_id] = (multi, flat)
        elif mtype == ord('D'):
            (msg_id,) = struct.unpack_from('<H', body, 0)
            if msg_id not in subs:
                continue
            multi, flat = subs[msg_id]
            off = 2
            rec = {'topic': topic, 'multi_id': multi}
            chars = {}
            for n, code in flat:
                if n.startswith('_padding'):  # as pyulog's ulog2csv
                    off += struct.calcsize(code)
                    continue
                (v,) = struct.unpack_from('<' + code, body, off)
                off += struct.calcsize(code)
                if code == 'c':
                    base = n.split('[')[0]
                    chars.setdefault(base, b'')
                    chars[base] += v
                    continue
                if code == '?':
                    v = int(v)
                if code in 'fd' and (v != v or v in (float('inf'), float('-inf'))):
                    continue  # NaN and infinities are left out (JSON has no such numbers)
                rec[n] = v
            for base, b in chars.items():
                rec[base] = b.split(b'\0')[0].decode('latin-1')
            if rec.get('timestamp', 0) == 0:
                continue
            print(json.dumps(rec))
            written += 1
            if limit and written >= limit:
                break


main()
