// The 3D view of one run: the posed components, ligament bundles coloured by force, muscle
// fibres over their wrap cylinders with the tangent points, and the contact patches coloured by
// pressure. Units mm, ground frame N (X anterior, Y up, Z lateral for a right knee).
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { mergeVertices } from "three/examples/jsm/utils/BufferGeometryUtils.js";
import { channel } from "./data.js";

// Phong shading: cheap to compile and draw, also on a software WebGL (headless tests).
const MATERIAL = {
  femur: { color: 0xb8bcc4, specular: 0x666666, shininess: 60 },
  insert: { color: 0xeae6da, specular: 0x111111, shininess: 10 },
  patella: { color: 0xe2ddd0, specular: 0x111111, shininess: 10 },
};
// Multisampling costs a software WebGL (SwiftShader, as in headless browsers) more than the
// rest of a frame: off there.
const SOFTWARE_GL = (() => {
  try {
    const gl = document.createElement("canvas").getContext("webgl2");
    const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : "";
    gl?.getExtension("WEBGL_lose_context")?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(name);
  } catch {
    return false;
  }
})();
const FIBRE_COLOUR = { quadriceps: 0xd9534f, hamstrings: 0x5b8def, gastrocnemius: 0x9b59b6 };

// Blue (low) to red (high) through green and yellow.
export function heat(t, out = new THREE.Color()) {
  const x = Math.min(1, Math.max(0, t));
  return out.setHSL((1 - x) * 0.66, 0.9, 0.5);
}

export class KneeScene {
  constructor(container, run) {
    this.run = run;
    this.sample = 0;
    let t = performance.now();
    this.renderer = new THREE.WebGLRenderer({ antialias: !SOFTWARE_GL, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0xffffff);
    container.appendChild(this.renderer.domElement);
    this.container = container;
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(300, 500, 400);
    this.scene.add(sun);
    this.camera = new THREE.PerspectiveCamera(35, 1, 1, 5000);
    this.timings = { renderer_ms: performance.now() - t };
    t = performance.now();

    // One group per body, placed by its pose each sample; meshes in the body frame.
    this.bodies = {};
    for (const body of run.bodies) {
      const g = new THREE.Group();
      g.matrixAutoUpdate = false;
      g.name = body;
      this.bodies[body] = g;
      this.scene.add(g);
    }
    for (const m of run.meshes) {
      let geometry = new THREE.BufferGeometry();
      geometry.setAttribute("position", new THREE.BufferAttribute(m.triangles, 3));
      geometry = mergeVertices(geometry, 1e-3);
      geometry.computeVertexNormals();
      const look = MATERIAL[m.body] || MATERIAL.insert;
      const mesh = new THREE.Mesh(
        geometry,
        new THREE.MeshPhongMaterial({ ...look, side: THREE.DoubleSide }),
      );
      mesh.name = m.name;
      this.bodies[m.body].add(mesh);
    }

    this.timings.meshes_ms = performance.now() - t;

    // Ligament bundles: one segment each, coloured by force over the run's peak.
    const nb = run.ligaments.names.length;
    this.bundleForce = run.ligaments.names.map((n) => channel(run, `ligament_${n}_force_N`));
    this.bundlePeakN = Math.max(1, ...this.bundleForce.flat().filter(Number.isFinite));
    this.ligGeometry = new THREE.BufferGeometry();
    this.ligGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(nb * 6), 3));
    this.ligGeometry.setAttribute("color", new THREE.BufferAttribute(new Float32Array(nb * 6), 3));
    this.scene.add(new THREE.LineSegments(this.ligGeometry, new THREE.LineBasicMaterial({ vertexColors: true })));

    // Muscle fibres: a polyline each (over the wrap), tangent points as dots.
    const k = run.fibres.points_per_fibre;
    this.fibreLines = run.fibres.names.map((name, f) => {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(k * 3), 3));
      const line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: FIBRE_COLOUR[run.fibres.groups[f]] }));
      line.name = name;
      this.scene.add(line);
      return line;
    });
    this.tangentGeometry = new THREE.BufferGeometry();
    this.tangentGeometry.setAttribute(
      "position",
      new THREE.BufferAttribute(new Float32Array(run.fibres.names.length * 6), 3),
    );
    this.scene.add(new THREE.Points(this.tangentGeometry, new THREE.PointsMaterial({ color: 0x222222, size: 4 })));

    // Contact patches: the points in contact, in the cloud body's frame, coloured by pressure.
    // The colour scale's top: the 99th percentile of every pressure of the run (a few points
    // at the edges of a patch reach far higher).
    const all = Uint16Array.from(run.patches.flatMap((p) => Array.from(p.kPa))).sort();
    this.pressurePeakKPa = Math.max(1, all.length ? all[Math.floor(0.99 * (all.length - 1))] : 1);
    this.patches = run.patches.map((p) => {
      let most = 0;
      for (let i = 0; i + 1 < p.offsets.length; i++) most = Math.max(most, p.offsets[i + 1] - p.offsets[i]);
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.BufferAttribute(new Float32Array(Math.max(1, most) * 3), 3));
      g.setAttribute("color", new THREE.BufferAttribute(new Float32Array(Math.max(1, most) * 3), 3));
      const points = new THREE.Points(g, new THREE.PointsMaterial({ size: 2.2, vertexColors: true, depthTest: false }));
      points.renderOrder = 2;
      points.name = p.name;
      this.bodies[p.body].add(points);
      return { data: p, points, geometry: g };
    });

    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.render());
    this.setSample(0);
    this.setView("sagittal");
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const w = this.container.clientWidth || 400, h = this.container.clientHeight || 400;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  // The camera on an anatomical axis through the joint: sagittal (from lateral, +Z), frontal
  // (from anterior, +X), axial (from above, +Y).
  setView(name) {
    const target = new THREE.Vector3().setFromMatrixPosition(this.bodies.insert.matrix);
    target.y += 15;
    const d = 280;
    const offset = { sagittal: [0, 0, d], frontal: [d, 0, 0], axial: [0.01, d, 0] }[name];
    this.camera.position.copy(target).add(new THREE.Vector3(...offset));
    this.camera.up.set(0, 1, 0);
    this.controls.target.copy(target);
    this.controls.update();
    this.view = name;
    this.render();
  }

  setSample(i) {
    const run = this.run;
    this.sample = i = Math.max(0, Math.min(run.samples - 1, i));
    for (const [body, g] of Object.entries(this.bodies)) {
      const m = run.pose[body].subarray(12 * i, 12 * i + 12);
      g.matrix.set(m[0], m[1], m[2], m[9], m[3], m[4], m[5], m[10], m[6], m[7], m[8], m[11], 0, 0, 0, 1);
      g.matrixWorldNeedsUpdate = true;
    }
    const nb = run.ligaments.names.length;
    const lp = this.ligGeometry.attributes.position, lc = this.ligGeometry.attributes.color;
    lp.array.set(run.ligaments.ends.subarray(6 * nb * i, 6 * nb * (i + 1)));
    const c = new THREE.Color();
    for (let b = 0; b < nb; b++) {
      const f = this.bundleForce[b] ? this.bundleForce[b][i] : 0;
      heat(f / this.bundlePeakN, c);
      if (!(f > 0)) c.setRGB(0.6, 0.6, 0.6);  // slack
      for (const e of [0, 1]) c.toArray(lc.array, 6 * b + 3 * e);
    }
    lp.needsUpdate = lc.needsUpdate = true;
    this.ligGeometry.computeBoundingSphere();

    const k = run.fibres.points_per_fibre, nf = run.fibres.names.length;
    this.fibreLines.forEach((line, f) => {
      const a = line.geometry.attributes.position;
      a.array.set(run.fibres.lines.subarray(3 * k * (nf * i + f), 3 * k * (nf * i + f + 1)));
      a.needsUpdate = true;
      line.geometry.computeBoundingSphere();
    });
    const t = this.tangentGeometry.attributes.position;
    t.array.set(run.fibres.tangents.subarray(6 * nf * i, 6 * nf * (i + 1)));
    for (let j = 0; j < t.array.length; j++) if (!Number.isFinite(t.array[j])) t.array[j] = 1e6;  // off screen
    t.needsUpdate = true;

    for (const p of this.patches) {
      const d = p.data, begin = d.offsets[i], end = d.offsets[i + 1];
      const pos = p.geometry.attributes.position, col = p.geometry.attributes.color;
      for (let j = begin; j < end; j++) {
        const q = d.index[j], o = 3 * (j - begin);
        pos.array[o] = d.cloud[3 * q];
        pos.array[o + 1] = d.cloud[3 * q + 1];
        pos.array[o + 2] = d.cloud[3 * q + 2];
        heat(d.kPa[j] / this.pressurePeakKPa, c).toArray(col.array, o);
      }
      p.geometry.setDrawRange(0, end - begin);
      pos.needsUpdate = col.needsUpdate = true;
      p.geometry.computeBoundingSphere();
    }
    this.render();
  }

  // Renders at the next frame, once however often it is asked for.
  render() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => this.draw());
  }

  draw() {
    const t = performance.now();
    this.pending = false;
    this.renderer.render(this.scene, this.camera);
    this.lastDrawMs = performance.now() - t;
    this.firstDrawMs ??= this.lastDrawMs;
  }

  // For tests: the drawn image's grey-level variance and a small fingerprint of it.
  pixels() {
    this.draw();
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return { w, h, px };
  }
}
