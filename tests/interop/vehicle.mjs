// A MAVLink vehicle written with node-mavlink (an independent MAVLink implementation, npm
// node-mavlink 2.3.0 + mavlink-mappings 1.0.21-20250824-1, pinned in package-lock.json), for the
// interoperability test of ohby's mission-upload (tests/interop/run.sh).
//
// usage: node vehicle.mjs --port-file FILE --log FILE [--serve ITEMS.json] [--max-run-s S]
//                         [--signing-key HEXFILE]
//
// Listens on UDP 127.0.0.1 (a free port, written to --port-file), answers the last peer it heard,
// and speaks the vehicle side of the MAVLink mission protocol (mission, fence and rally types):
// upload (MISSION_COUNT -> MISSION_REQUEST_INT per item -> MISSION_ACK, committed only when every
// item arrived), download (MISSION_REQUEST_LIST -> MISSION_COUNT -> MISSION_ITEM_INT per request,
// legacy MISSION_REQUEST too), MISSION_CLEAR_ALL, MISSION_SET_CURRENT, COMMAND_LONG (acknowledged
// ACCEPTED). It sends HEARTBEAT, MISSION_CURRENT and GLOBAL_POSITION_INT at 2 Hz. --serve preloads
// the mission (type 0) from a JSON list of MISSION_ITEM_INT fields. Every completed upload,
// command and clear is logged as one JSON line to --log, so the test can check what arrived.
// With --signing-key (a file of 64 hex digits) it signs what it sends (link id 1, see sign()) and ignores frames whose signature does not match (counted
// in the log as rejected), as a vehicle with MAVLink 2 signing enforced does.
import dgram from 'node:dgram';
import fs from 'node:fs';
import { PassThrough } from 'node:stream';
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, MavLinkPacketSignature, minimal, common,
} from 'node-mavlink';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
const log = (rec) => fs.appendFileSync(args.log, JSON.stringify(rec) + '\n');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const SYSID = 1, COMPID = 1;
const key = args['signing-key']
  ? Buffer.from(fs.readFileSync(args['signing-key'], 'utf8').trim(), 'hex') : null;
const protocol = new MavLinkProtocolV2(SYSID, COMPID, key ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
let seqOut = 0;
let peer = null;
const sock = dgram.createSocket('udp4');

// Signs a serialized frame with node-mavlink's MavLinkPacketSignature (its SHA-256 signature
// over key + frame + link id + timestamp). The timestamp is ours: node-mavlink's own
// MavLinkProtocolV2.sign stamps Date.now() in 10 us units without the spec's "+1 for every
// message", so two frames sent in one millisecond carry the same timestamp, and a receiver that
// enforces the replay rule as the MAVLink C library does (a timestamp not greater than the
// stream's last is a replay) drops the second (found by this test: the MISSION_ACK that follows a
// MISSION_CURRENT in the same millisecond was lost and the upload timed out).
let lastStamp = 0;
function sign(buf) {
  const out = Buffer.concat([buf, Buffer.alloc(MavLinkPacketSignature.SIGNATURE_LENGTH)]);
  const s = new MavLinkPacketSignature(out);
  lastStamp = Math.max(lastStamp + 1, (Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100);
  s.linkId = 1;
  s.timestamp = lastStamp;
  s.signature = s.calculate(key);
  return out;
}

function send(msg) {
  if (!peer) return;
  let buf = protocol.serialize(msg, seqOut);
  if (key) buf = sign(buf);
  seqOut = (seqOut + 1) & 255;
  sock.send(buf, peer.port, peer.address);
}

// Stored missions by type (0 mission, 1 fence, 2 rally); current item; pending upload.
const missions = { 0: [], 1: [], 2: [] };
if (args.serve) missions[0] = JSON.parse(fs.readFileSync(args.serve, 'utf8'));
let current = 0;
let upload = null;  // { type, count, items, next }

function ack(type, result) {
  const m = new common.MissionAck();
  m.targetSystem = 255; m.targetComponent = 190;
  m.type = result; m.missionType = type;
  send(m);
}

function requestItem(type, seq) {
  const m = new common.MissionRequestInt();
  m.targetSystem = 255; m.targetComponent = 190;
  m.seq = seq; m.missionType = type;
  send(m);
}

function itemFields(it) {
  return {
    seq: it.seq, frame: it.frame, command: it.command, current: it.current,
    autocontinue: it.autocontinue, param1: it.param1, param2: it.param2, param3: it.param3,
    param4: it.param4, x: it.x, y: it.y, z: it.z,
  };
}

function sendItem(type, seq) {
  const src = missions[type][seq];
  const m = new common.MissionItemInt();
  m.targetSystem = 255; m.targetComponent = 190;
  Object.assign(m, itemFields(src));
  m.seq = seq; m.missionType = type;
  send(m);
}

let rejected = 0;
function handle(packet) {
  if (key && !(packet.signature && packet.signature.matches(key))) {
    if (rejected++ === 0) log({ event: 'rejected', reason: packet.signature ? 'bad signature' : 'unsigned' });
    return;
  }
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  const d = packet.protocol.data(packet.payload, clazz);
  switch (packet.header.msgid) {
    case common.MissionCount.MSG_ID: {
      upload = { type: d.missionType, count: d.count, items: [], next: 0 };
      if (d.count === 0) {
        missions[d.missionType] = [];
        log({ event: 'uploaded', mission_type: d.missionType, items: [] });
        ack(d.missionType, 0);
        upload = null;
      } else {
        requestItem(upload.type, 0);
      }
      break;
    }
    case common.MissionItemInt.MSG_ID: {
      if (!upload || d.missionType !== upload.type) break;
      if (d.seq !== upload.next) {  // a repeat or out of order: ask again for the one we need
        requestItem(upload.type, upload.next);
        break;
      }
      upload.items.push(itemFields(d));
      upload.next += 1;
      if (upload.next < upload.count) {
        requestItem(upload.type, upload.next);
      } else {
        missions[upload.type] = upload.items;
        log({ event: 'uploaded', mission_type: upload.type, items: upload.items });
        ack(upload.type, 0);  // MAV_MISSION_ACCEPTED
        upload = null;
      }
      break;
    }
    case common.MissionRequestList.MSG_ID: {
      const m = new common.MissionCount();
      m.targetSystem = 255; m.targetComponent = 190;
      m.count = missions[d.missionType].length; m.missionType = d.missionType;
      send(m);
      break;
    }
    case common.MissionRequestInt.MSG_ID:
    case common.MissionRequest.MSG_ID: {
      if (d.seq < missions[d.missionType].length) sendItem(d.missionType, d.seq);
      else ack(d.missionType, 13);  // MAV_MISSION_INVALID_SEQUENCE
      break;
    }
    case common.MissionAck.MSG_ID:
      break;  // end of a download
    case common.MissionClearAll.MSG_ID: {
      missions[d.missionType] = [];
      log({ event: 'cleared', mission_type: d.missionType });
      ack(d.missionType, 0);
      break;
    }
    case common.MissionSetCurrent.MSG_ID: {
      current = d.seq;
      log({ event: 'set_current', seq: d.seq });
      sendCurrent();
      break;
    }
    case common.CommandLong.MSG_ID: {
      log({
        event: 'command', command: d.command, confirmation: d.confirmation,
        params: [d._param1, d._param2, d._param3, d._param4, d._param5, d._param6, d._param7],
      });
      const m = new common.CommandAck();
      m.command = d.command; m.result = 0;  // MAV_RESULT_ACCEPTED
      m.targetSystem = packet.header.sysid; m.targetComponent = packet.header.compid;
      send(m);
      break;
    }
    default:
      break;
  }
}

function sendCurrent() {
  const m = new common.MissionCurrent();
  m.seq = current; m.total = missions[0].length;
  m.missionState = missions[0].length ? 2 : 1;  // MISSION_STATE_NOT_STARTED / NO_MISSION
  send(m);
}

const t0 = Date.now();
function telemetry() {
  const hb = new minimal.Heartbeat();
  hb.type = 2;        // MAV_TYPE_QUADROTOR
  hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
  hb.baseMode = 1; hb.customMode = 0;
  hb.systemStatus = 3;  // MAV_STATE_STANDBY
  hb.mavlinkVersion = 3;
  send(hb);
  sendCurrent();
  const p = new common.GlobalPositionInt();
  p.timeBootMs = Date.now() - t0;
  p.lat = 450000000; p.lon = 100000000; p.alt = 120000; p.relativeAlt = 0;
  p.vx = 0; p.vy = 0; p.vz = 0; p.hdg = 0;
  send(p);
}

const input = new PassThrough();
input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', handle);
sock.on('message', (buf, rinfo) => {
  peer = { address: rinfo.address, port: rinfo.port };
  input.write(buf);
});
sock.bind(0, '127.0.0.1', () => {
  fs.writeFileSync(args['port-file'], String(sock.address().port));
});
setInterval(telemetry, 500);
setTimeout(() => process.exit(0), 1000 * Number(args['max-run-s'] || 60));
