// bullseye's interactive 3D view: one per target, from the scene data inlined in the
// report ("bullseye-scene/1", pipeline/report/scene_3d.hpp). Needs three.js and its
// OrbitControls, inlined before this script. Research use only.
(function () {
  'use strict';

  function decode(base64, Type) {
    var text = atob(base64);
    var bytes = new Uint8Array(text.length);
    for (var i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  function fixed(x) { return (Math.round(x * 10) / 10).toFixed(1); }

  function makeViewer(section) {
    var status = section.querySelector('.viewer-status');
    var holder = section.querySelector('.viewer-canvas');
    var data = JSON.parse(section.querySelector('.viewer-data').textContent);
    var origin = data.origin_ras;
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      status.textContent = 'This browser cannot show the 3D view (no WebGL); the pictures above show the same plan.';
      return null;
    }
    status.textContent = 'Drag to rotate, scroll to zoom, right-drag to pan; click the anatomy for its ' +
                         'position (RAS, mm). The insertion point is white, the target green.';
    var width = holder.clientWidth || 800;
    var height = holder.clientHeight || 420;
    renderer.setPixelRatio(1);
    renderer.setSize(width, height);
    holder.appendChild(renderer.domElement);
    var background = 0x10131a;
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(background);
    var camera = new THREE.PerspectiveCamera(40, width / height, 0.5, 5000);
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var light = new THREE.DirectionalLight(0xffffff, 0.7);
    camera.add(light);
    scene.add(camera);

    var layers = {};
    var box = new THREE.Box3();
    data.layers.forEach(function (layer) {
      var geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(decode(layer.positions, Float32Array), 3));
      geometry.setIndex(new THREE.BufferAttribute(decode(layer.indices, Uint32Array), 1));
      var coloured = typeof layer.colours === 'string';
      if (coloured)
        geometry.setAttribute('color', new THREE.BufferAttribute(decode(layer.colours, Float32Array), 3));
      geometry.computeVertexNormals();
      var material = new THREE.MeshLambertMaterial({
        color: coloured ? 0xffffff : new THREE.Color(layer.colour[0], layer.colour[1], layer.colour[2]),
        vertexColors: coloured ? THREE.VertexColors : THREE.NoColors,
        transparent: layer.opacity < 1, opacity: layer.opacity, depthWrite: layer.opacity >= 1,
        side: THREE.DoubleSide
      });
      var mesh = new THREE.Mesh(geometry, material);
      mesh.name = layer.name;
      scene.add(mesh);
      layers[layer.name] = mesh;
      if (layer.name !== 'lung') {
        geometry.computeBoundingBox();
        box.union(geometry.boundingBox);
      }
    });
    function point(name, colour) {
      var p = data.points[name];
      if (!p) return;
      var sphere = new THREE.Mesh(new THREE.SphereGeometry(1.2, 16, 12),
                                  new THREE.MeshLambertMaterial({ color: colour }));
      sphere.position.set(p[0], p[1], p[2]);
      sphere.name = name;
      scene.add(sphere);
      box.expandByPoint(sphere.position);
    }
    point('target', 0x22cc55);
    point('insertion', 0xffffff);

    var centre = box.getCenter(new THREE.Vector3());
    var size = Math.max(box.getSize(new THREE.Vector3()).length(), 20);
    camera.up.set(0, 0, 1);  // superior up
    camera.position.copy(centre).add(new THREE.Vector3(0.0, -1.2 * size, 0.35 * size));  // anterior view
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.update();
    controls.saveState();
    function draw() { renderer.render(scene, camera); }
    controls.addEventListener('change', draw);

    section.querySelectorAll('input[data-layer]').forEach(function (box) {
      box.addEventListener('change', function () {
        var mesh = layers[box.getAttribute('data-layer')];
        if (mesh) mesh.visible = box.checked;
        draw();
      });
    });
    section.querySelector('.viewer-reset').addEventListener('click', function () {
      controls.reset();
      draw();
    });
    var raycaster = new THREE.Raycaster();
    renderer.domElement.addEventListener('click', function (event) {
      var rect = renderer.domElement.getBoundingClientRect();
      var ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
                                  -((event.clientY - rect.top) / rect.height) * 2 + 1);
      raycaster.setFromCamera(ndc, camera);
      var visible = scene.children.filter(function (o) { return o.isMesh && o.visible; });
      var hits = raycaster.intersectObjects(visible);
      if (hits.length === 0) return;
      var p = hits[0].point;
      status.textContent = (hits[0].object.name || 'point') + ' at RAS (' + fixed(p.x + origin[0]) + ', ' +
                           fixed(p.y + origin[1]) + ', ' + fixed(p.z + origin[2]) + ') mm';
    });
    draw();

    // For the tests: how many pixels are not background, drawn now.
    function litPixels() {
      draw();
      var gl = renderer.getContext();
      var w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      var pixels = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      var bg = [(background >> 16) & 255, (background >> 8) & 255, background & 255];
      var lit = 0;
      for (var i = 0; i < pixels.length; i += 4)
        if (Math.abs(pixels[i] - bg[0]) + Math.abs(pixels[i + 1] - bg[1]) + Math.abs(pixels[i + 2] - bg[2]) > 24) ++lit;
      return lit;
    }
    return { layers: layers, draw: draw, litPixels: litPixels };
  }

  var viewers = [];
  function start(section) {
    if (section.getAttribute('data-started')) return;
    section.setAttribute('data-started', '1');
    try {  // one view that fails leaves the others, and says so in its status line
      var viewer = makeViewer(section);
      if (viewer) viewers.push({ section: section, viewer: viewer });
    } catch (e) {
      section.querySelector('.viewer-status').textContent = 'The 3D view could not be shown (' + e.message + ').';
    }
  }
  var sections = Array.prototype.slice.call(document.querySelectorAll('section.viewer'));
  var selftest = location.hash === '#viewer-selftest';
  // Each view is a WebGL context, and browsers keep only about 16: a view starts when
  // it first comes near the screen, so a report with many targets shows them all.
  if (selftest || typeof IntersectionObserver === 'undefined') {
    sections.forEach(start);
  } else {
    var observer = new IntersectionObserver(function (entries) {
      entries.forEach(function (entry) {
        if (entry.isIntersecting) {
          observer.unobserve(entry.target);
          start(entry.target);
        }
      });
    }, { rootMargin: '300px' });
    sections.forEach(function (section) { observer.observe(section); });
  }
  // report.html#viewer-selftest: each view's lit pixels, and with the airway wall
  // hidden, as data attributes (tests/pipeline/test_report_browser.cpp reads them).
  if (selftest) {
    viewers.forEach(function (v) {
      v.section.setAttribute('data-lit-pixels', String(v.viewer.litPixels()));
      var airway = v.viewer.layers.airway;
      if (airway) {
        airway.visible = false;
        v.section.setAttribute('data-lit-pixels-without-airway', String(v.viewer.litPixels()));
        airway.visible = true;
        v.viewer.draw();
      }
    });
    document.body.setAttribute('data-viewer-selftest', String(viewers.length));
  }
})();
