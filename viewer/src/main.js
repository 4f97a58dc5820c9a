// The replay viewer: plays the animated glTF that ercs-worker replay embeds in
// the page (base64 GLB in <script id="ercs-replay">), with orbit controls and
// a timeline. Everything it needs is inline: it fetches nothing, so the page
// works from file://. document.title ends as "ready" once the first frame is
// drawn, or "error: ..." (the headless browser test reads it).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

function fail(message) {
  document.title = 'error: ' + message;
  const box = document.getElementById('error');
  box.textContent = 'Replay viewer: ' + message;
  box.style.display = 'block';
}

window.addEventListener('error', (e) => fail(e.message || String(e.error)));
window.addEventListener('unhandledrejection', (e) => fail(String(e.reason && e.reason.message || e.reason)));

function readReplay() {
  const text = document.getElementById('ercs-replay').textContent;
  let data;
  try {
    data = JSON.parse(text);
  } catch (e) {
    throw new Error('no replay data in this page (open a page written by ercs-worker replay)');
  }
  if (!data || typeof data.glb !== 'string') throw new Error('replay data has no "glb" field');
  return data;
}

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes.buffer;
}

function parseGltf(buffer) {
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(buffer, '', resolve, (e) => reject(new Error('glTF: ' + (e.message || e))));
  });
}

function describe(meta, element) {
  const lines = [];
  const title = `${meta.morphology} / ${meta.task}` + (meta.replicate ? ` / replicate ${meta.replicate}` : '');
  lines.push(`<b>${escapeHtml(title)}</b>  sweep '${escapeHtml(meta.sweep)}', experiment ${meta.experiment}`);
  lines.push(`generation ${meta.generation}, individual ${meta.index} (job ${meta.job}, seed ${meta.seed})`);
  lines.push(`stored fitness ${meta.stored_fitness}, replayed ${meta.replayed_fitness}` +
             (meta.valid ? '' : ' (invalid evaluation)'));
  lines.push(meta.deterministic
    ? '<span class="good">fitness reproduced bit for bit</span>'
    : '<span class="bad">DETERMINISM FAILURE: the replay does not reproduce the stored fitness</span>');
  lines.push(`<span title="drag: orbit, right-drag: pan, wheel: zoom, space: play/pause">` +
             `${meta.parts} parts, ${meta.frames} frames, ${Number(meta.duration_s).toFixed(2)} s</span>`);
  element.innerHTML = lines.join('\n');
}

function escapeHtml(text) {
  return String(text).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

async function main() {
  const data = readReplay();
  const meta = data.meta || {};
  describe(meta, document.getElementById('info'));

  const gltf = await parseGltf(decodeBase64(data.glb));
  const container = document.getElementById('view');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    throw new Error('WebGL is not available in this browser (' + e.message + ')');
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.shadowMap.enabled = true;
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe6ee);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  sun.castShadow = true;
  sun.shadow.mapSize.set(2048, 2048);
  scene.add(sun, sun.target);
  scene.add(gltf.scene);
  const grid = new THREE.GridHelper(60, 60, 0x8899aa, 0xaab4c0);  // 1 m squares
  grid.position.y = 0.002;
  scene.add(grid);

  const parts = [];
  gltf.scene.traverse((node) => {
    if (node.isMesh) {
      node.castShadow = true;
      node.receiveShadow = true;
    }
    if (node.userData && node.userData.kind === 'part') parts.push(node);  // glTF extras
  });
  if (parts.length === 0) throw new Error('the glTF has no part nodes (extras.kind = "part")');

  const clip = gltf.animations[0];
  if (!clip) throw new Error('the glTF has no animation');
  const mixer = new THREE.AnimationMixer(gltf.scene);
  mixer.clipAction(clip).play();
  const duration = clip.duration;

  // the animat's centre (mean of the parts), for the camera and the sun
  const centre = new THREE.Vector3();
  const scratch = new THREE.Vector3();
  function animatCentre() {
    centre.set(0, 0, 0);
    for (const p of parts) centre.add(p.getWorldPosition(scratch));
    return centre.multiplyScalar(1 / parts.length);
  }

  const camera = new THREE.PerspectiveCamera(45, container.clientWidth / container.clientHeight, 0.05, 500);
  mixer.setTime(0);
  gltf.scene.updateMatrixWorld(true);
  const start = animatCentre().clone();
  const box = new THREE.Box3();
  for (const p of parts) box.expandByObject(p);
  const size = Math.max(2, box.getSize(scratch).length());
  camera.position.set(start.x + 0.9 * size, start.y + 0.8 * size, start.z + 1.2 * size);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(start);
  controls.update();

  // timeline
  const playButton = document.getElementById('play');
  const scrub = document.getElementById('scrub');
  const timeLabel = document.getElementById('time');
  const speed = document.getElementById('speed');
  const follow = document.getElementById('follow');
  scrub.max = String(duration);
  let playing = true;
  let t = 0;
  const setPlaying = (on) => { playing = on; playButton.textContent = on ? 'Pause' : 'Play'; };
  playButton.addEventListener('click', () => setPlaying(!playing));
  scrub.addEventListener('input', () => { t = Number(scrub.value); setPlaying(false); });
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target === document.body) { e.preventDefault(); setPlaying(!playing); }
  });
  window.addEventListener('resize', () => {
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(container.clientWidth, container.clientHeight);
  });

  const last = start.clone();
  let previous = performance.now();
  let first = true;
  function frame(now) {
    const dt = Math.min(Math.max((now - previous) / 1000, 0), 0.1);
    previous = now;
    if (playing) {
      t += dt * Number(speed.value);
      if (t > duration) t = 0;  // loop
      scrub.value = String(t);
    }
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const c = animatCentre();
    if (follow.checked) {
      // move camera and target with the animat, keeping the user's orbit
      scratch.subVectors(c, last);
      camera.position.add(scratch);
      controls.target.add(scratch);
    }
    last.copy(c);
    sun.position.set(c.x + 6, c.y + 12, c.z + 4);
    sun.target.position.copy(c);
    controls.update();
    timeLabel.textContent = `${t.toFixed(2)} / ${duration.toFixed(2)} s`;
    renderer.render(scene, camera);
    if (first) {
      first = false;
      document.title = 'ready';
    }
    requestAnimationFrame(frame);
  }
  requestAnimationFrame(frame);
}

main().catch((e) => fail(e.message || String(e)));
