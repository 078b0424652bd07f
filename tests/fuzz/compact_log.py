#!/usr/bin/env python3
"""Compacts a ULog or DataFlash log into a small fuzz seed: its definitions and a few samples of the
topics the decoders turn into records (usage: compact_log.py IN OUT; writes nothing for other files)."""
import struct, sys, os
BASIC = {'int8_t','uint8_t','int16_t','uint16_t','int32_t','uint32_t','int64_t','uint64_t','float','double','bool','char'}
WANT = {'sensor_combined','vehicle_gps_position','sensor_gps','vehicle_attitude','vehicle_global_position',
        'vehicle_attitude_groundtruth','vehicle_global_position_groundtruth'}
def ulog(b, per_id=6, others=2):
    if b[:7] != b'ULog\x01\x12\x35': return None
    msgs = []; off = 16
    while off + 3 <= len(b):
        size, t = struct.unpack_from('<HB', b, off)
        if off + 3 + size > len(b): break
        msgs.append((chr(t), bytearray(b[off:off + 3 + size]))); off += 3 + size
    formats = {}
    for c, m in msgs:
        if c == 'F':
            name, _, fields = m[3:].decode('latin1').partition(':')
            formats[name] = [f.split(' ')[0].split('[')[0] for f in fields.split(';') if f]
    subs = {}; kept_names = []; n_other = 0
    for c, m in msgs:
        if c == 'A':
            mid = struct.unpack_from('<H', m, 4)[0]; name = m[6:].decode('latin1')
            if name in WANT or n_other < others:
                if name not in WANT: n_other += 1
                subs[mid] = name; kept_names.append(name)
    need = set(); stack = list(kept_names)
    while stack:
        n = stack.pop()
        if n in need: continue
        need.add(n); stack += [t for t in formats.get(n, []) if t not in BASIC]
    out = bytearray(b[:16]); counts = {}; kept_p = 0; logs = 0
    for c, m in msgs:
        if c == 'B' and len(m) >= 43:
            m[3 + 8] &= 0xFE; m[3 + 16:3 + 40] = bytes(24)
        elif c in 'IMQ': continue
        elif c == 'F':
            if m[3:].decode('latin1').partition(':')[0] not in need: continue
        elif c == 'A':
            if struct.unpack_from('<H', m, 4)[0] not in subs: continue
        elif c == 'P':
            kept_p += 1
            if kept_p > 4: continue
        elif c == 'D':
            mid = struct.unpack_from('<H', m, 3)[0]
            if mid not in subs: continue
            counts[mid] = counts.get(mid, 0) + 1
            if counts[mid] > per_id: continue
        elif c in 'LCSO':
            logs += 1
            if logs > 6: continue
        elif c == 'R': continue
        out += m
    return bytes(out)
def dataflash(b, per_type=4):
    if b[:2] != b'\xa3\x95': return None
    lengths = {128: 89}; out = bytearray(); off = 0; counts = {}
    while off + 3 <= len(b):
        if b[off] != 0xA3 or b[off + 1] != 0x95: off += 1; continue
        t = b[off + 2]
        if t not in lengths: off += 1; continue
        n = lengths[t]
        msg = b[off:off + n]
        if len(msg) < n: break
        off += n
        if t == 128:
            lengths[msg[3]] = msg[4]
        else:
            counts[t] = counts.get(t, 0) + 1
            if counts[t] > per_type: continue
        out += msg
    return bytes(out)
src, dst = sys.argv[1], sys.argv[2]
b = open(src, 'rb').read()
r = ulog(b) if src.endswith('.ulg') else dataflash(b)
if r: open(dst, 'wb').write(r)
