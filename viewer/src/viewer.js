// photogram's 3D viewer: the point clouds, the mesh and the camera frusta of a reconstruction, drawn
// with three.js. The scene comes from a JSON block in the page (id "photogram-scene") that
// photogram/report/viewer.py writes; binary arrays are base64 (little-endian float32 / uint8 / uint32).
// A "textured_mesh" layer carries texture coordinates (glTF convention: origin at the atlas's top-left)
// and its textures as image data URLs ("colour", and "thermal" when the thermal atlas exists), switched
// by the "texture" menu; positions are photogram's world frame like every other layer's.
// Bundled with esbuild into src/photogram/report/assets/viewer.js (npm run build in viewer/).
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

function decode(b64, Type) {
  if (!b64) return new Type(0);
  const text = atob(b64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  return new Type(bytes.buffer, 0, bytes.byteLength / Type.BYTES_PER_ELEMENT);
}

// perceptual colour map (viridis-like, 5 stops) for scalar fields such as temperature
const STOPS = [[0.267, 0.005, 0.329], [0.231, 0.322, 0.545], [0.129, 0.569, 0.549], [0.369, 0.788, 0.384],
  [0.993, 0.906, 0.144]];
function colormap(t) {
  const x = Math.min(Math.max(t, 0), 1) * (STOPS.length - 1);
  const i = Math.min(Math.floor(x), STOPS.length - 2);
  const f = x - i;
  return STOPS[i].map((a, k) => a + f * (STOPS[i + 1][k] - a));
}

function quantile(values, q) {
  const finite = Array.from(values).filter(Number.isFinite).sort((a, b) => a - b);
  if (!finite.length) return 0;
  return finite[Math.min(finite.length - 1, Math.max(0, Math.round(q * (finite.length - 1))))];
}

function scalarColors(values) {
  const lo = quantile(values, 0.02);
  const hi = quantile(values, 0.98);
  const out = new Float32Array(values.length * 3);
  for (let i = 0; i < values.length; i++) {
    const c = colormap(hi > lo ? (values[i] - lo) / (hi - lo) : 0.5);
    out.set(c, 3 * i);
  }
  return { colors: out, lo, hi };
}

function el(tag, attrs = {}, text = "") {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text) node.textContent = text;
  return node;
}

function frustumSegments(cam, depth) {
  const R = cam.world_from_cam; // row-major 3x3
  const C = cam.center;
  const toWorld = (x, y, z) => [0, 1, 2].map((r) => C[r] + R[3 * r] * x + R[3 * r + 1] * y + R[3 * r + 2] * z);
  const w = cam.width, h = cam.height, f = cam.focal, cx = cam.cx, cy = cam.cy;
  const corners = [[0, 0], [w, 0], [w, h], [0, h]].map(([u, v]) => toWorld((u - cx) / f * depth,
    (v - cy) / f * depth, depth));
  const seg = [];
  for (let k = 0; k < 4; k++) seg.push(C, corners[k], corners[k], corners[(k + 1) % 4]);
  return seg.flat();
}

function main() {
  const block = document.getElementById("photogram-scene");
  const root = document.getElementById("photogram-viewer");
  if (!block || !root) return;
  const scene3 = JSON.parse(block.textContent);
  const width = () => root.clientWidth || 800;
  const height = () => root.clientHeight || 600;

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width(), height());
  renderer.setClearColor(new THREE.Color(scene3.background || "#101418"));
  root.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(50, width() / height(), 1e-3, 1e6);
  const up = scene3.up || [0, -1, 0];
  camera.up.set(up[0], up[1], up[2]);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;

  const bounds = new THREE.Box3();
  const layers = {};
  let pointSize = scene3.point_size || 2.0;
  const pointMaterials = [];
  // textures of the textured meshes: loaded asynchronously from their data URLs (render on arrival)
  const textureState = { total: 0, loaded: 0, failed: 0 };
  const textureLoader = new THREE.TextureLoader();
  const maxAnisotropy = renderer.capabilities.getMaxAnisotropy();
  function loadTexture(entry, layerName, key) {
    textureState.total += 1;
    const texture = textureLoader.load(entry.image, () => { textureState.loaded += 1; render(); }, undefined,
      () => {
        textureState.failed += 1;
        console.error(`photogram viewer: the ${key} texture of ${layerName} could not be decoded`);
      });
    texture.flipY = false; // glTF texture coordinates: v = 0 is the top row of the atlas
    texture.colorSpace = THREE.SRGBColorSpace;
    texture.anisotropy = maxAnisotropy;
    return texture;
  }
  for (const layer of scene3.layers || []) {
    const positions = decode(layer.positions, Float32Array);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    let colors = null;
    let textures = null;
    if (layer.kind !== "textured_mesh") {
      const rgb = decode(layer.colors, Uint8Array);
      colors = new Float32Array(rgb.length);
      for (let i = 0; i < rgb.length; i++) colors[i] = rgb[i] / 255;
      geometry.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    }
    let object;
    if (layer.kind === "textured_mesh") {
      geometry.setAttribute("uv", new THREE.BufferAttribute(decode(layer.uvs, Float32Array), 2));
      geometry.setIndex(new THREE.BufferAttribute(decode(layer.faces, Uint32Array), 1));
      textures = {};
      for (const [key, entry] of Object.entries(layer.textures || {})) textures[key] = loadTexture(entry, layer.name, key);
      object = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ map: textures.colour || null,
        side: THREE.DoubleSide }));
    } else if (layer.kind === "mesh") {
      geometry.setIndex(new THREE.BufferAttribute(decode(layer.faces, Uint32Array), 1));
      geometry.computeVertexNormals();
      object = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide }));
    } else {
      const material = new THREE.PointsMaterial({ size: pointSize, sizeAttenuation: false, vertexColors: true });
      pointMaterials.push(material);
      object = new THREE.Points(geometry, material);
    }
    object.visible = layer.visible !== false;
    scene.add(object);
    const scalars = {};
    for (const [name, field] of Object.entries(layer.scalars || {})) {
      scalars[name] = { ...field, values: decode(field.values, Float32Array) };
    }
    layers[layer.name] = { object, geometry, rgb: colors, scalars, layer, textures };
    if (positions.length && !scene3.bounds) {
      const q = (axis, p) => quantile(positions.filter((_, i) => i % 3 === axis), p);
      bounds.expandByPoint(new THREE.Vector3(q(0, 0.02), q(1, 0.02), q(2, 0.02)));
      bounds.expandByPoint(new THREE.Vector3(q(0, 0.98), q(1, 0.98), q(2, 0.98)));
    }
  }

  if (scene3.bounds) {  // robust bounds computed by the writer (2nd..98th percentile per axis)
    bounds.expandByPoint(new THREE.Vector3(...scene3.bounds[0]));
    bounds.expandByPoint(new THREE.Vector3(...scene3.bounds[1]));
  }

  // camera frusta, and their centres as pickable points
  const cams = scene3.cameras || [];
  const centres = cams.map((c) => new THREE.Vector3(...c.center));
  centres.forEach((c) => bounds.expandByPoint(c));
  const size = bounds.isEmpty() ? 1 : bounds.getSize(new THREE.Vector3()).length();
  let spacing = size * 0.03;
  if (centres.length > 1) {
    const nearest = centres.map((c, i) => Math.min(...centres.filter((_, j) => j !== i).map((d) => c.distanceTo(d))));
    spacing = nearest.sort((a, b) => a - b)[Math.floor(nearest.length / 2)] || spacing;
  }
  const depth = Math.max(Math.min(spacing * 0.8, size * 0.08), size * 0.01);
  const framesGroup = new THREE.Group();
  if (cams.length) {
    const segments = new Float32Array(cams.flatMap((c) => frustumSegments(c, depth)));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(segments, 3));
    framesGroup.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: 0xff5533 })));
    const centreGeometry = new THREE.BufferGeometry().setFromPoints(centres);
    const picks = new THREE.Points(centreGeometry, new THREE.PointsMaterial({ size: 7, sizeAttenuation: false,
      color: 0xffaa33 }));
    picks.name = "camera-centres";
    framesGroup.add(picks);
  }
  scene.add(framesGroup);

  // initial view: from behind the cameras, looking at the middle of the points
  const target = bounds.isEmpty() ? new THREE.Vector3() : bounds.getCenter(new THREE.Vector3());
  const meanCam = centres.length ? centres.reduce((a, b) => a.clone().add(b)).divideScalar(centres.length) : null;
  let eye;
  const radius = 0.5 * (size || 1);
  const fitDistance = (0.6 * radius) / Math.tan((camera.fov * Math.PI) / 360);
  if (meanCam && meanCam.distanceTo(target) > 1e-9) {
    // from behind and above the cameras, far enough back that the whole scene fits
    const away = meanCam.clone().sub(target);
    const dir = away.clone().add(new THREE.Vector3(...up).multiplyScalar(0.35 * away.length())).normalize();
    eye = target.clone().add(dir.multiplyScalar(Math.max(1.15 * away.length(), fitDistance)));
  } else {
    eye = target.clone().add(new THREE.Vector3(0, 0, fitDistance));
  }
  camera.position.copy(eye);
  camera.near = Math.max(size * 1e-4, 1e-6);
  camera.far = size * 100 + 1;
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();

  // UI: layers, colour mode, point size, picked camera
  const panel = el("div", { class: "pg-panel" });
  panel.appendChild(el("b", {}, scene3.title || "reconstruction"));
  const legend = el("div", { class: "pg-legend" });
  for (const [name, entry] of Object.entries(layers)) {
    const label = el("label");
    const box = el("input", { type: "checkbox", "data-layer": name });
    box.checked = entry.object.visible;
    box.addEventListener("change", () => { entry.object.visible = box.checked; render(); });
    const count = entry.layer.num_faces !== undefined ? `${entry.layer.num_faces} faces`
      : entry.layer.count ?? entry.geometry.attributes.position.count;
    label.append(box, ` ${name} (${count})`);
    panel.appendChild(el("br"));
    panel.appendChild(label);
  }
  const camLabel = el("label");
  const camBox = el("input", { type: "checkbox" });
  camBox.checked = true;
  camBox.addEventListener("change", () => { framesGroup.visible = camBox.checked; render(); });
  camLabel.append(camBox, ` cameras (${cams.length})`);
  panel.append(el("br"), camLabel);
  const fields = new Set();
  Object.values(layers).forEach((e) => Object.keys(e.scalars).forEach((k) => fields.add(k)));
  if (fields.size) {
    const select = el("select", { id: "pg-colour" });
    select.appendChild(el("option", { value: "rgb" }, "colour: RGB"));
    fields.forEach((f) => select.appendChild(el("option", { value: f }, `colour: ${f}`)));
    select.addEventListener("change", () => setColour(select.value));
    panel.append(el("br"), select);
  }
  // texture menu: the colour atlas or the thermal one (colour-mapped), when a textured mesh has both
  const textureModes = new Set();
  Object.values(layers).forEach((e) => Object.keys(e.textures || {}).forEach((k) => textureModes.add(k)));
  const textureLegend = el("div", { class: "pg-legend pg-texture-legend" });
  if (textureModes.size > 1) {
    const select = el("select", { id: "pg-texture" });
    for (const mode of textureModes) {
      const unit = Object.values(layers).map((e) => e.layer.textures?.[mode]?.unit).find(Boolean);
      select.appendChild(el("option", { value: mode }, `texture: ${mode}${unit ? ` (${unit})` : ""}`));
    }
    select.addEventListener("change", () => setTexture(select.value));
    panel.append(el("br"), select);
  }
  const slider = el("input", { type: "range", min: "1", max: "8", step: "0.5", value: String(pointSize) });
  slider.addEventListener("input", () => { pointSize = Number(slider.value); pointMaterials.forEach((m) => { m.size = pointSize; }); render(); });
  const sizeLabel = el("label", {}, "point size ");
  sizeLabel.appendChild(slider);
  panel.append(el("br"), sizeLabel, legend, textureLegend);
  root.appendChild(panel);
  const info = el("div", { class: "pg-info" });
  info.style.display = "none";
  root.appendChild(info);

  function setColour(mode) {
    legend.textContent = "";
    for (const entry of Object.values(layers)) {
      const attr = entry.geometry.attributes.color;
      if (!attr) continue; // a textured mesh: its colours are its texture (setTexture)
      if (mode === "rgb" || !entry.scalars[mode]) {
        attr.array.set(entry.rgb);
      } else {
        const { colors, lo, hi } = scalarColors(entry.scalars[mode].values);
        attr.array.set(colors);
        const unit = entry.scalars[mode].unit || "";
        const bar = el("div", { class: "pg-colourbar" });
        bar.appendChild(el("span", {}, `${lo.toFixed(1)} ${unit}`));
        bar.appendChild(el("span", { class: "pg-gradient" }));
        bar.appendChild(el("span", {}, `${hi.toFixed(1)} ${unit}`));
        legend.replaceChildren(el("div", {}, `${mode} (${entry.layer.name})`), bar);
      }
      attr.needsUpdate = true;
    }
    render();
  }

  // show texture ``mode`` ("colour" or "thermal") on the textured meshes that have it, with its legend
  let textureMode = "colour";
  function setTexture(mode) {
    textureMode = mode;
    textureLegend.textContent = "";
    for (const entry of Object.values(layers)) {
      if (!entry.textures) continue;
      const key = entry.textures[mode] ? mode : "colour";
      entry.object.material.map = entry.textures[key] || null;
      entry.object.material.needsUpdate = true;
      const info = (entry.layer.textures || {})[key];
      if (!info) continue;
      textureLegend.appendChild(el("div", {}, `${entry.layer.name}: ${key} texture ${info.width}x${info.height}`));
      if (key === "thermal") {
        const unit = info.unit || "";
        const bar = el("div", { class: "pg-colourbar" });
        bar.appendChild(el("span", {}, `${Number(info.min).toFixed(1)} ${unit}`));
        const gradient = el("span", { class: "pg-gradient" });
        if (info.gradient && info.gradient.length > 1) gradient.style.background = `linear-gradient(90deg, ${info.gradient.join(", ")})`;
        bar.appendChild(gradient);
        bar.appendChild(el("span", {}, `${Number(info.max).toFixed(1)} ${unit}`));
        textureLegend.appendChild(bar);
        const offsets = info.offsets_applied === true ? "per-image drift offsets applied; "
          : info.offsets_applied === false ? "as measured (no per-image offsets); " : "";
        textureLegend.appendChild(el("div", { class: "pg-note" }, `${offsets}black: no data`));
      }
      if (info.note) textureLegend.appendChild(el("div", { class: "pg-note" }, info.note));
    }
    render();
  }
  if (textureModes.size) setTexture("colour");

  const raycaster = new THREE.Raycaster();
  raycaster.params.Points.threshold = depth * 0.4;
  renderer.domElement.addEventListener("click", (event) => {
    const rect = renderer.domElement.getBoundingClientRect();
    const mouse = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(mouse, camera);
    const picks = framesGroup.getObjectByName("camera-centres");
    const hit = picks && framesGroup.visible ? raycaster.intersectObject(picks)[0] : null;
    if (!hit) { info.style.display = "none"; return; }
    showCamera(hit.index);
  });
  function showCamera(index) {
    const cam = cams[index];
    info.replaceChildren(el("b", {}, cam.name));
    if (cam.thumbnail) info.appendChild(el("img", { src: cam.thumbnail, alt: cam.name }));
    for (const [k, v] of Object.entries(cam.info || {})) info.appendChild(el("div", {}, `${k}: ${v}`));
    info.style.display = "block";
    window.photogramViewer.selected = cam.name;
  }

  function render() { renderer.render(scene, camera); }
  controls.addEventListener("change", render);
  window.addEventListener("resize", () => {
    camera.aspect = width() / height();
    camera.updateProjectionMatrix();
    renderer.setSize(width(), height());
    render();
  });
  render();
  window.photogramViewer = {
    ready: true,
    readyMs: performance.now(), // since navigation start: the load time the report benchmark prints
    points: Object.values(layers).reduce((n, e) => n + e.geometry.attributes.position.count, 0),
    cameras: cams.length,
    showCamera,
    setColour,
    setTexture,
    get texture() { return textureMode; },
    textures: textureState, // {total, loaded, failed}: the textured meshes' images, loaded asynchronously
    selected: null,
  };
}

// A viewer that cannot start (no WebGL in this browser, a damaged scene block) says so in its box and in
// window.photogramViewer.error, instead of leaving an empty dark rectangle.
function start() {
  try {
    main();
  } catch (error) {
    const root = document.getElementById("photogram-viewer");
    const message = `The 3D view could not start: ${error && error.message ? error.message : error}` +
      (/webgl/i.test(String(error && error.message)) ? " (this browser has WebGL disabled or unavailable)" : "");
    if (root) {
      const box = document.createElement("div");
      box.className = "pg-error";
      box.textContent = message;
      root.appendChild(box);
    }
    window.photogramViewer = { ready: false, error: message };
    console.error(message);
  }
}

if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
else start();
