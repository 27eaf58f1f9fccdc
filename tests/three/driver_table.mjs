// Runs the three.js driver through tests/drivers/frames.json: node driver_table.mjs MODULE TABLE.
// The module is an emitted <effect>.three.js (4 player slots, 2 shot slots) next to a
// node_modules/three; each frame's ops go to the driver of one swayMaterial(), and the
// uniforms it then holds are printed by semantic, one object per frame (JSON on stdout).
import { readFileSync } from "node:fs";
import { pathToFileURL } from "node:url";
import { MeshStandardMaterial } from "three";

const [modulePath, tablePath] = process.argv.slice(2);
const mod = await import(pathToFileURL(modulePath).href);
const table = JSON.parse(readFileSync(tablePath, "utf8"));
const sway = mod.swayMaterial(new MeshStandardMaterial(), { players: table.players, shots: table.shots });
const driver = mod.createSwayDriver([sway], { shotLifetime: table.shot_lifetime });
const run = {
  update: (t) => driver.update(t),
  set_wind: (w) => driver.setWind(w),
  set_players: (players) => driver.setPlayers(players),
  add_shot: (point, direction, strength) => driver.addShot(point, direction, strength),
};
const plain = (v) => (typeof v === "number" ? v : Array.isArray(v) ? v.map(plain) : v.toArray());
const frames = table.frames.map((frame) => {
  for (const [op, ...args] of frame.ops) run[op](...args);
  const held = {};
  for (const u of mod.UNIFORMS) if (u.kind === "input") held[u.semantic] = plain(sway.uniforms[u.name].value);
  return held;
});
process.stdout.write(JSON.stringify({ sizes: sway.sizes, timePeriod: mod.TIME_PERIOD, frames }));
