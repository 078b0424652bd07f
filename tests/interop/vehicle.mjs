// A MAVLink vehicle written with node-mavlink (an independent MAVLink implementation, npm
// node-mavlink 2.3.0 + mavlink-mappings 1.0.21-20250824-1, pinned in package-lock.json), for the
// interoperability tests of ohby's mission-upload (tests/interop/run.sh, trials.sh).
//
// usage: node vehicle.mjs --port-file FILE --log FILE [--serve ITEMS.json] [--max-run-s S]
//                         [--signing-key HEXFILE] [--home LAT,LON] [MODES]
//
// Listens on UDP 127.0.0.1 (a free port, written to --port-file), answers the last peer it heard,
// and speaks the vehicle side of the MAVLink mission protocol (mission, fence and rally types):
// upload (MISSION_COUNT -> MISSION_REQUEST_INT per item -> MISSION_ACK, committed only when every
// item arrived), download (MISSION_REQUEST_LIST -> MISSION_COUNT -> MISSION_ITEM_INT per request,
// legacy MISSION_REQUEST too), MISSION_CLEAR_ALL, MISSION_SET_CURRENT, COMMAND_LONG (each one
// carried out, no deduplication). It does not re-acknowledge a repeated final item: a lost final
// MISSION_ACK stays lost, as with vehicles that forget a finished transfer.
// Commands: MAV_CMD_MISSION_START, DO_PAUSE_CONTINUE and NAV_RETURN_TO_LAUNCH move a mission state
// (no flight: the vehicle stays at home; armed from the start until it is cleared or the mission
// is replaced); MAV_CMD_REQUEST_MESSAGE answers AUTOPILOT_VERSION (capabilities MISSION_INT,
// MAVLINK2, MISSION_FENCE, MISSION_RALLY) and HOME_POSITION; MAV_CMD_SET_MESSAGE_INTERVAL sets the
// period of GLOBAL_POSITION_INT, MISSION_CURRENT and HOME_POSITION (others UNSUPPORTED). It sends
// HEARTBEAT at 2 Hz, MISSION_CURRENT and GLOBAL_POSITION_INT at 2 Hz unless asked otherwise.
// --serve preloads the mission (type 0) from a JSON list of MISSION_ITEM_INT fields. Every
// completed upload, command, clear and mode event is logged as one JSON line to --log.
// With --signing-key (a file of 64 hex digits) it signs what it sends (link id 1, see sign()) and
// ignores frames whose signature does not match (counted in the log as rejected).
//
// Modes, as vehicles in the field behave:
//   --no-mission-types     no fence or rally protocol: mission_type is ignored (every transfer is
//                          a mission transfer, answered with mission type 0), and AUTOPILOT_VERSION
//                          lacks MISSION_FENCE and MISSION_RALLY (older autopilots)
//   --no-autopilot-version MAV_CMD_REQUEST_MESSAGE and REQUEST_AUTOPILOT_CAPABILITIES are UNSUPPORTED
//   --no-position          never sends GLOBAL_POSITION_INT (SET_MESSAGE_INTERVAL for it is
//                          acknowledged ACCEPTED all the same); HOME_POSITION still on request
//   --silent-mid-transfer-s S  at the middle item of the first mission upload or download of more
//                          than one item, sends nothing and ignores everything for S seconds (a
//                          radio drop-out); an upload under way is abandoned, never committed
//   --drop P --seed N      drops each datagram, in and out, with probability P (seeded: runs
//                          repeat for the same traffic)
//   --ignore-clear-all     MISSION_CLEAR_ALL is neither carried out nor acknowledged
//   --ignore-pause         DO_PAUSE_CONTINUE 0 (pause) is neither carried out nor acknowledged
import dgram from 'node:dgram';
import fs from 'node:fs';
import { PassThrough } from 'node:stream';
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, MavLinkPacketSignature, minimal, common,
} from 'node-mavlink';
import * as standard from 'mavlink-mappings/dist/lib/standard.js';

const FLAGS = new Set(['no-mission-types', 'no-autopilot-version', 'no-position', 'ignore-clear-all', 'ignore-pause']);
const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), FLAGS.has(a.slice(2)) ? true : all[i + 1]]);
  return acc;
}, []));
const log = (rec) => fs.appendFileSync(args.log, JSON.stringify(rec) + '\n');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...standard.REGISTRY };
const SYSID = 1, COMPID = 1;
const noTypes = !!args['no-mission-types'];
const noVersion = !!args['no-autopilot-version'];
const noPosition = !!args['no-position'];
const ignoreClear = !!args['ignore-clear-all'];
const ignorePause = !!args['ignore-pause'];
const silentS = Number(args['silent-mid-transfer-s'] || 0);
const dropP = Number(args.drop || 0);
const [homeLat, homeLon] = (args.home || '45,10').split(',').map(Number);
const key = args['signing-key']
  ? Buffer.from(fs.readFileSync(args['signing-key'], 'utf8').trim(), 'hex') : null;
const protocol = new MavLinkProtocolV2(SYSID, COMPID, key ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
let seqOut = 0;
let peer = null;
const sock = dgram.createSocket('udp4');

// Seeded loss (mulberry32), one draw per datagram in either direction.
let rngState = (Number(args.seed || 1) >>> 0) || 1;
function random() {
  rngState = (rngState + 0x6D2B79F5) >>> 0;
  let t = rngState;
  t = Math.imul(t ^ (t >>> 15), t | 1);
  t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
  return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
}
const dropped = () => dropP > 0 && random() < dropP;

// Silence (a radio drop-out): nothing sent, nothing heard, until silentUntil.
let silentUntil = 0;
let silenceUsed = silentS <= 0;
const silent = () => Date.now() < silentUntil;
function goSilent(why) {
  if (silenceUsed) return;
  silenceUsed = true;
  silentUntil = Date.now() + 1000 * silentS;
  log({ event: 'silent', seconds: silentS, during: why });
  upload = null;  // abandoned: never committed
}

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
  if (!peer || silent()) return;
  let buf = protocol.serialize(msg, seqOut);
  if (key) buf = sign(buf);
  seqOut = (seqOut + 1) & 255;
  if (dropped()) return;
  sock.send(buf, peer.port, peer.address);
}

// Stored missions by type (0 mission, 1 fence, 2 rally); current item; pending upload.
const missions = { 0: [], 1: [], 2: [] };
if (args.serve) missions[0] = JSON.parse(fs.readFileSync(args.serve, 'utf8'));
let current = 0;
let upload = null;  // { type, count, items, next }
// Mission state (MISSION_STATE): 1 no mission, 2 not started, 3 active, 4 paused, 5 complete.
let state = missions[0].length ? 2 : 1;
let armed = false;
const typeOf = (t) => (noTypes ? 0 : t);

function ack(type, result) {
  const m = new common.MissionAck();
  m.targetSystem = 255; m.targetComponent = 190;
  m.type = result; m.missionType = typeOf(type);
  send(m);
}

function requestItem(type, seq) {
  const m = new common.MissionRequestInt();
  m.targetSystem = 255; m.targetComponent = 190;
  m.seq = seq; m.missionType = typeOf(type);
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
  m.seq = seq; m.missionType = typeOf(type);
  send(m);
}

function commandAck(packet, command, result) {
  const m = new common.CommandAck();
  m.command = command; m.result = result;
  m.targetSystem = packet.header.sysid; m.targetComponent = packet.header.compid;
  send(m);
}

// Message streams: period [ms] of GLOBAL_POSITION_INT (33), MISSION_CURRENT (42), HOME_POSITION
// (242); 0 off. Defaults as vehicles send them unasked.
const DEFAULT_PERIOD = { 33: noPosition ? 0 : 500, 42: 500, 242: 0 };
const period = { ...DEFAULT_PERIOD };
const due = { 33: 0, 42: 0, 242: 0 };

function autopilotVersion() {
  const m = new standard.AutopilotVersion();
  // MAV_PROTOCOL_CAPABILITY: MISSION_INT 4, MAVLINK2 8192, MISSION_FENCE 16384, MISSION_RALLY 32768
  m.capabilities = BigInt(4 | 8192 | (noTypes ? 0 : 16384 | 32768));
  m.flightCustomVersion = new Array(8).fill(0);
  m.middlewareCustomVersion = new Array(8).fill(0);
  m.osCustomVersion = new Array(8).fill(0);
  m.uid2 = new Array(18).fill(0);
  send(m);
}

function homePosition() {
  const m = new common.HomePosition();
  m.latitude = Math.round(homeLat * 1e7); m.longitude = Math.round(homeLon * 1e7); m.altitude = 120000;
  m.q = [1, 0, 0, 0];
  m.timeUsec = BigInt(Date.now() - t0) * 1000n;
  send(m);
}

function command(packet, d) {
  log({
    event: 'command', command: d.command, confirmation: d.confirmation,
    params: [d._param1, d._param2, d._param3, d._param4, d._param5, d._param6, d._param7],
  });
  const ACCEPTED = 0, DENIED = 2, UNSUPPORTED = 3;
  switch (d.command) {
    case 512: {  // MAV_CMD_REQUEST_MESSAGE
      if (d._param1 === 148 && !noVersion) { commandAck(packet, d.command, ACCEPTED); autopilotVersion(); return; }
      if (d._param1 === 242) { commandAck(packet, d.command, ACCEPTED); homePosition(); return; }
      commandAck(packet, d.command, UNSUPPORTED);
      return;
    }
    case 520:  // MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
      if (noVersion) { commandAck(packet, d.command, UNSUPPORTED); return; }
      commandAck(packet, d.command, ACCEPTED); autopilotVersion();
      return;
    case 410:  // MAV_CMD_GET_HOME_POSITION
      commandAck(packet, d.command, ACCEPTED); homePosition();
      return;
    case 511: {  // MAV_CMD_SET_MESSAGE_INTERVAL: param1 id, param2 interval [us] (0 default, -1 off)
      const id = d._param1;
      if (!(id in period)) { commandAck(packet, d.command, UNSUPPORTED); return; }
      const us = d._param2;
      if (us === -1) period[id] = 0;
      else if (us === 0) period[id] = DEFAULT_PERIOD[id];
      else if (us > 0) period[id] = us / 1000;
      else { commandAck(packet, d.command, DENIED); return; }
      if (id === 33 && noPosition) period[id] = 0;  // accepted, never sent
      commandAck(packet, d.command, ACCEPTED);
      return;
    }
    case 300:  // MAV_CMD_MISSION_START
      if (!missions[0].length) { commandAck(packet, d.command, DENIED); return; }
      current = Math.max(0, Math.min(missions[0].length - 1, Math.round(d._param1)));
      state = 3; armed = true;
      break;
    case 193:  // MAV_CMD_DO_PAUSE_CONTINUE
      if (d._param1 === 0 && ignorePause) { log({ event: 'pause_ignored' }); return; }
      if (d._param1 === 0 && state === 3) state = 4;
      else if (d._param1 === 1 && (state === 4 || state === 2) && missions[0].length) { state = 3; armed = true; }
      break;
    case 20:  // MAV_CMD_NAV_RETURN_TO_LAUNCH: home, where it already is; landed
      armed = false;
      if (state === 3 || state === 4) state = missions[0].length ? 4 : 1;
      break;
    default:
      commandAck(packet, d.command, UNSUPPORTED);
      return;
  }
  log({ event: 'state', state, armed });
  commandAck(packet, d.command, ACCEPTED);
  sendCurrent();
}

let rejected = 0;
function handle(packet) {
  if (silent()) return;
  if (key && !(packet.signature && packet.signature.matches(key))) {
    if (rejected++ === 0) log({ event: 'rejected', reason: packet.signature ? 'bad signature' : 'unsigned' });
    return;
  }
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) return;
  const d = packet.protocol.data(packet.payload, clazz);
  if ('missionType' in d) d.missionType = typeOf(d.missionType);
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
      if (upload.type === 0 && upload.count > 1 && d.seq === Math.floor(upload.count / 2)) {
        goSilent('upload');
        if (silent()) break;
      }
      upload.items.push(itemFields(d));
      upload.next += 1;
      if (upload.next < upload.count) {
        requestItem(upload.type, upload.next);
      } else {
        missions[upload.type] = upload.items;
        log({ event: 'uploaded', mission_type: upload.type, items: upload.items });
        if (upload.type === 0) { current = 0; state = upload.items.length ? 2 : 1; armed = false; }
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
      const n = missions[d.missionType].length;
      if (d.missionType === 0 && n > 1 && d.seq === Math.floor(n / 2)) {
        goSilent('download');
        if (silent()) break;
      }
      if (d.seq < n) sendItem(d.missionType, d.seq);
      else ack(d.missionType, 13);  // MAV_MISSION_INVALID_SEQUENCE
      break;
    }
    case common.MissionAck.MSG_ID:
      break;  // end of a download
    case common.MissionClearAll.MSG_ID: {
      if (ignoreClear) { log({ event: 'clear_ignored', mission_type: d.missionType }); break; }
      missions[d.missionType] = [];
      log({ event: 'cleared', mission_type: d.missionType });
      if (d.missionType === 0) state = 1;
      ack(d.missionType, 0);
      break;
    }
    case common.MissionSetCurrent.MSG_ID: {
      current = d.seq;
      log({ event: 'set_current', seq: d.seq });
      sendCurrent();
      break;
    }
    case common.CommandLong.MSG_ID:
      command(packet, d);
      break;
    default:
      break;
  }
}

function sendCurrent() {
  const m = new common.MissionCurrent();
  m.seq = current; m.total = missions[0].length;
  m.missionState = missions[0].length ? state : 1;
  send(m);
}

function heartbeat() {
  const hb = new minimal.Heartbeat();
  hb.type = 2;        // MAV_TYPE_QUADROTOR
  hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
  hb.baseMode = 1 | (armed ? 128 : 0);  // CUSTOM_MODE_ENABLED, SAFETY_ARMED
  hb.customMode = 0;
  hb.systemStatus = armed ? 4 : 3;  // MAV_STATE_ACTIVE / STANDBY
  hb.mavlinkVersion = 3;
  send(hb);
}

function position() {
  const p = new common.GlobalPositionInt();
  p.timeBootMs = Date.now() - t0;
  p.lat = Math.round(homeLat * 1e7); p.lon = Math.round(homeLon * 1e7); p.alt = 120000; p.relativeAlt = 0;
  p.vx = 0; p.vy = 0; p.vz = 0; p.hdg = 0;
  send(p);
}

const t0 = Date.now();
let nextHeartbeat = 0;
function tick() {
  const now = Date.now();
  if (now >= nextHeartbeat) { heartbeat(); nextHeartbeat = now + 500; }
  const senders = { 33: position, 42: sendCurrent, 242: homePosition };
  for (const id of [33, 42, 242]) {
    if (period[id] > 0 && now >= due[id]) { senders[id](); due[id] = now + period[id]; }
  }
}

const input = new PassThrough();
input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser()).on('data', handle);
sock.on('message', (buf, rinfo) => {
  if (silent() || dropped()) return;
  peer = { address: rinfo.address, port: rinfo.port };
  input.write(buf);
});
sock.bind(0, '127.0.0.1', () => {
  fs.writeFileSync(args['port-file'], String(sock.address().port));
});
setInterval(tick, 20);
setTimeout(() => process.exit(0), 1000 * Number(args['max-run-s'] || 60));
