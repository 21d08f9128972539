// 3D view (three.js from npm, through the page's import map): the MuJoCo scene built once
// per SceneModel from its geoms (planes, spheres, capsules, ellipsoids, cylinders, boxes;
// meshes as their bounding boxes, which is all the SceneModel carries), one group per
// body moved by the streamed BodyPoses. z is up, as in MuJoCo. Orbit camera (drag turns,
// right-drag or shift-drag pans, wheel zooms); follow mode keeps the robot's base at the
// orbit target. The occupancy grid lies on the floor as a texture with nearest filtering.
// Draws only when something changed and the view is shown.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GEOM } from './geometry.js';

const PLANE_EXTENT = 30; // m, for MuJoCo's infinite planes (size 0)

export class View3D {
  constructor(container, store) {
    this.container = container;
    this.store = store;
    this.visible = false;
    this.follow = true;
    this.frames = 0; // renders
    this.meshes = 0; // geoms built for the current scene
    this.bodies = [];
    this.error = null;
    this._dirty = true;
    this._sceneKey = null;
    try {
      this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (err) {
      this.error = String(err.message || err);
      const p = document.createElement('p');
      p.className = 'view3d-error';
      p.textContent = `3D view unavailable: ${this.error}`;
      container.append(p);
      return;
    }
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setClearColor(0x0b0f14);
    this.renderer.domElement.dataset.testid = 'view3d-canvas';
    container.append(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.02, 200);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-4, -6, 5);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.3);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.requestDraw());
    this.controls.addEventListener('start', () => { this._userMoved = true; });

    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x202830, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(5, -4, 10);
    this.scene.add(sun);
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.mapMesh = null;
    this._mapVersion = -1;

    new ResizeObserver(() => this._resize()).observe(container);
    this._resize();
  }

  setVisible(v) {
    this.visible = v;
    if (v) { this._resize(); this.requestDraw(); }
  }

  requestDraw() {
    this._dirty = true;
    if (this._pending || !this.renderer) return;
    this._pending = true;
    requestAnimationFrame(() => {
      this._pending = false;
      if (this.visible && this._dirty) this.draw();
    });
  }

  _resize() {
    if (!this.renderer) return;
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestDraw();
  }

  _geometry(g) {
    const [sx, sy, sz] = g.size;
    switch (g.type) {
      case GEOM.PLANE:
        return new THREE.PlaneGeometry(2 * (sx || PLANE_EXTENT), 2 * (sy || PLANE_EXTENT));
      case GEOM.SPHERE:
        return new THREE.SphereGeometry(sx, 24, 16);
      case GEOM.ELLIPSOID: {
        const geo = new THREE.SphereGeometry(1, 24, 16);
        geo.scale(sx, sy, sz);
        return geo;
      }
      case GEOM.CAPSULE: {
        const geo = new THREE.CapsuleGeometry(sx, 2 * sy, 6, 20);
        geo.rotateX(Math.PI / 2); // three's axis is y, MuJoCo's is z
        return geo;
      }
      case GEOM.CYLINDER: {
        const geo = new THREE.CylinderGeometry(sx, sx, 2 * sy, 32);
        geo.rotateX(Math.PI / 2);
        return geo;
      }
      case GEOM.BOX:
      case GEOM.MESH:
        if (!(sx > 0 && sy > 0)) return null;
        return new THREE.BoxGeometry(2 * sx, 2 * sy, 2 * (sz || 0.001));
      default:
        return null;
    }
  }

  // Builds the scene once per SceneModel (a new reset count or a new geom list).
  _build() {
    const sc = this.store.scene;
    const key = sc ? `${sc.resetCount}:${sc.geoms.length}:${sc.bodyNames.length}` : null;
    if (key === this._sceneKey) return;
    this._sceneKey = key;
    for (const child of [...this.world.children]) {
      this.world.remove(child);
      child.traverse((o) => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
    }
    this.bodies = [];
    this.meshes = 0;
    if (!sc) return;
    for (let i = 0; i < sc.bodyNames.length; i++) {
      const grp = new THREE.Group();
      grp.name = sc.bodyNames[i];
      this.world.add(grp);
      this.bodies.push(grp);
    }
    for (const g of sc.geoms) {
      const alpha = g.rgba[3];
      if (alpha < 0.05) continue; // collision-only geoms
      const geo = this._geometry(g);
      if (!geo) continue;
      const mat = new THREE.MeshStandardMaterial({
        color: new THREE.Color(g.rgba[0], g.rgba[1], g.rgba[2]),
        roughness: 0.8, metalness: 0.05,
        transparent: alpha < 0.999, opacity: alpha,
      });
      if (g.type === GEOM.PLANE) { mat.color.multiplyScalar(0.45); mat.side = THREE.DoubleSide; }
      const mesh = new THREE.Mesh(geo, mat);
      mesh.position.set(g.lp[0], g.lp[1], g.lp[2]);
      mesh.quaternion.set(g.lq[1], g.lq[2], g.lq[3], g.lq[0]);
      mesh.name = g.name;
      (this.bodies[g.body] || this.world).add(mesh);
      this.meshes += 1;
    }
    this._userMoved = false;
    this.frameScene();
  }

  frameScene() {
    const box = new THREE.Box3();
    for (const b of this.bodies.slice(0, 1)) {
      b.traverse((o) => { if (o.isMesh && o.geometry.type !== 'PlaneGeometry') box.expandByObject(o); });
    }
    if (box.isEmpty()) return;
    const c = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const r = Math.max(size.x, size.y) * 0.75 + 1;
    this.controls.target.set(c.x, c.y, 0.3);
    this.camera.position.set(c.x - 0.35 * r, c.y - 0.8 * r, 0.75 * r);
    this.controls.update();
  }

  // The occupancy grid on the floor: free cells faint, occupied cells bright.
  _updateMap() {
    const st = this.store, m = st.map;
    if (!m || !m.grid || !m.grid.width || !st.mapToWorld) {
      if (this.mapMesh) this.mapMesh.visible = false;
      return;
    }
    if (this._mapVersion === st.mapGridVersion && this.mapMesh) {
      this.mapMesh.visible = this.showMap !== false;
      return;
    }
    this._mapVersion = st.mapGridVersion;
    const g = m.grid, W = g.width, H = g.height, data = g.data;
    const rgba = new Uint8Array(W * H * 4);
    for (let i = 0; i < W * H; i++) {
      const v = data[i];
      const o = 4 * i;
      if (v > 100) continue; // unknown
      const t = v / 100;
      rgba[o] = 60 + t * 190; rgba[o + 1] = 90 + t * 150; rgba[o + 2] = 140 + t * 110;
      rgba[o + 3] = t > 0.5 ? 230 : 70;
    }
    if (!this.mapMesh || this.mapMesh.userData.W !== W || this.mapMesh.userData.H !== H) {
      if (this.mapMesh) { this.scene.remove(this.mapMesh); this.mapMesh.geometry.dispose(); this.mapMesh.material.map.dispose(); this.mapMesh.material.dispose(); }
      const tex = new THREE.DataTexture(rgba, W, H, THREE.RGBAFormat);
      tex.magFilter = THREE.NearestFilter;
      tex.minFilter = THREE.NearestFilter;
      const geo = new THREE.PlaneGeometry(W * g.resolution, H * g.resolution);
      geo.translate((W * g.resolution) / 2, (H * g.resolution) / 2, 0);
      const mat = new THREE.MeshBasicMaterial({ map: tex, transparent: true, depthWrite: false });
      this.mapMesh = new THREE.Mesh(geo, mat);
      this.mapMesh.userData = { W, H };
      this.mapMesh.renderOrder = 1;
      this.scene.add(this.mapMesh);
    } else {
      this.mapMesh.material.map.image.data.set(rgba);
      this.mapMesh.material.map.needsUpdate = true;
    }
    this.mapMesh.material.map.needsUpdate = true;
    // Map frame -> world, then the grid origin within the map frame; 5 mm above the floor.
    const T = st.mapToWorld, o = g.origin || { x: 0, y: 0, yaw: 0 };
    const c = Math.cos(T.yaw), s = Math.sin(T.yaw);
    this.mapMesh.position.set(T.x + c * (o.x || 0) - s * (o.y || 0), T.y + s * (o.x || 0) + c * (o.y || 0), 0.005);
    this.mapMesh.rotation.set(0, 0, T.yaw + (o.yaw || 0));
    this.mapMesh.visible = this.showMap !== false;
  }

  draw() {
    if (!this.renderer) return;
    this._dirty = false;
    this._build();
    const st = this.store;
    for (let i = 1; i < this.bodies.length; i++) {
      const bp = st.bodyPose(i);
      if (!bp) continue;
      const b = this.bodies[i];
      b.position.set(bp.p[0], bp.p[1], bp.p[2]);
      b.quaternion.set(bp.q[1], bp.q[2], bp.q[3], bp.q[0]);
    }
    this._updateMap();
    const base = st.baseBody >= 0 ? this.bodies[st.baseBody] : null;
    if (this.follow && base) {
      // Keep the camera's offset from the target; move both with the robot.
      const delta = new THREE.Vector3(base.position.x, base.position.y, 0.3).sub(this.controls.target);
      this.controls.target.add(delta);
      this.camera.position.add(delta);
      this.controls.update();
    }
    this.renderer.render(this.scene, this.camera);
    this.frames += 1;
  }

  // Fraction of sampled pixels that differ from the clear colour (a test hook).
  coverage() {
    if (!this.renderer) return 0;
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(4);
    let lit = 0, n = 0;
    for (let y = 0.1; y < 1; y += 0.1) {
      for (let x = 0.1; x < 1; x += 0.1) {
        gl.readPixels(Math.floor(x * w), Math.floor(y * h), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
        n += 1;
        if (Math.abs(px[0] - 11) + Math.abs(px[1] - 15) + Math.abs(px[2] - 20) > 12) lit += 1;
      }
    }
    return lit / n;
  }
}
