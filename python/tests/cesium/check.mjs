// CesiumJS's own CZML loader (the @cesium/engine package) on a document relay wrote:
// it must load without errors, keep the clock and entities, and give back relay's
// positions. Node has no DOM; the loader only needs the names of two browser classes.
globalThis.Image ??= class Image {};
globalThis.HTMLCanvasElement ??= class HTMLCanvasElement {};
globalThis.HTMLImageElement ??= class HTMLImageElement {};
globalThis.HTMLVideoElement ??= class HTMLVideoElement {};
const { CzmlDataSource, JulianDate, ReferenceFrame } = await import("@cesium/engine");
const { readFileSync } = await import("node:fs");
const doc = JSON.parse(readFileSync(process.argv[2], "utf8"));
const ds = await CzmlDataSource.load(doc);
const out = {
  entities: ds.entities.values.map((e) => e.id),
  start: JulianDate.toIso8601(ds.clock.startTime, 6),
  stop: JulianDate.toIso8601(ds.clock.stopTime, 6),
  positions: {},
};
// The offsets to sample, s from the clock's start by entity id: JSON, or `@FILE` of JSON.
const asked = process.argv[3] ?? "{}";
const offsetsById = JSON.parse(asked.startsWith("@") ? readFileSync(asked.slice(1), "utf8") : asked);
for (const [id, offsets] of Object.entries(offsetsById)) {
  const e = ds.entities.getById(id);
  out.positions[id] = offsets.map((dt) => {
    const t = JulianDate.addSeconds(ds.clock.startTime, dt, new JulianDate());
    const p = e.position.getValueInReferenceFrame(t, ReferenceFrame.INERTIAL);
    return p ? [p.x, p.y, p.z] : null;
  });
}
console.log(JSON.stringify(out));
