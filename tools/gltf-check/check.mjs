// The independent glTF checks tests/gltf.rs runs (node, no browser):
//   node check.mjs validate FILE
//     → the Khronos glTF-Validator's report: {"errors": n, "warnings": n, "messages": [...]}
//   node check.mjs play FILE FRAMES FRAME_TIME
//     → three.js (GLTFLoader + AnimationMixer) plays the file's first animation and prints
//       {"names": [node names], "frames": [[[x, y, z] per node, cm] per frame]}, every node's
//       world position at t = frame × FRAME_TIME, in the file's node order.
import { readFileSync } from "node:fs";
import { basename } from "node:path";

const [command, file, ...rest] = process.argv.slice(2);
const bytes = readFileSync(file);

if (command === "validate") {
  const validator = await import("gltf-validator");
  const report = await validator.validateBytes(new Uint8Array(bytes), {
    uri: basename(file),
    maxIssues: 100,
  });
  const messages = report.issues.messages.map((m) => `${m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  console.log(JSON.stringify({
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    messages,
  }));
} else if (command === "play") {
  // three.js's FileLoader (a .gltf's data URI) reports progress with the
  // browser's ProgressEvent, which node lacks.
  globalThis.ProgressEvent ??= class ProgressEvent extends Event {
    constructor(type, init = {}) { super(type); Object.assign(this, init); }
  };
  const THREE = await import("three");
  const { GLTFLoader } = await import("three/examples/jsm/loaders/GLTFLoader.js");
  const [frames, frameTime] = [Number(rest[0]), Number(rest[1])];
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(buffer, "", resolve, reject));
  const scene = gltf.scene;
  // Every node in the file's node order (three.js renames nodes, so go by index).
  const nodes = [];
  scene.traverse((object) => {
    const association = gltf.parser.associations.get(object);
    if (association && association.nodes !== undefined) nodes[association.nodes] = object;
  });
  const mixer = new THREE.AnimationMixer(scene);
  // Played once and held: a repeating action would wrap the last frame's
  // time (the clip's duration) back to its start.
  const action = mixer.clipAction(gltf.animations[0]);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const position = new THREE.Vector3();
  const result = [];
  for (let frame = 0; frame < frames; frame++) {
    mixer.setTime(frame * frameTime);
    scene.updateMatrixWorld(true);
    result.push(nodes.map((node) => {
      node.getWorldPosition(position);
      return [position.x * 100, position.y * 100, position.z * 100];
    }));
  }
  console.log(JSON.stringify({ names: nodes.map((node) => node.name), frames: result }));
} else {
  console.error("usage: node check.mjs validate FILE | play FILE FRAMES FRAME_TIME");
  process.exit(2);
}
