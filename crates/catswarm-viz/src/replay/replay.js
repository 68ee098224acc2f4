// catswarm replay: draws the run embedded above on a canvas. No network, no libraries.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("catswarm-data").textContent);
  var T = D.steps;
  var N = D.robots.names.length;
  var B = D.blocks.names.length;

  // ---- decoding -------------------------------------------------------------------------
  function bytes(s) {
    var bin = atob(s);
    var a = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) a[i] = bin.charCodeAt(i);
    return a;
  }
  // Point sequences packed by the Rust side (encode.rs): "d8" or "f32".
  function unpack(p, counts) {
    var total = 0;
    for (var s = 0; s < counts.length; s++) total += counts[s];
    var out = new Float32Array(total * 2);
    if (p.format === "f32") {
      var raw = bytes(p.starts);
      out.set(new Float32Array(raw.buffer, 0, total * 2));
      return out;
    }
    var st = new Int32Array(bytes(p.starts).buffer);
    var d = new Int8Array(bytes(p.steps).buffer);
    var q = p.quantum, o = 0, di = 0, si = 0;
    for (s = 0; s < counts.length; s++) {
      if (!counts[s]) continue;
      var x = st[si++], y = st[si++];
      out[o++] = x / q; out[o++] = y / q;
      for (var k = 1; k < counts[s]; k++) {
        x += d[di++]; y += d[di++];
        out[o++] = x / q; out[o++] = y / q;
      }
    }
    return out;
  }
  function repeat(v, n) { var a = []; for (var i = 0; i < n; i++) a.push(v); return a; }

  var POS = unpack(D.robots.positions, repeat(T + 1, N)); // robot-major: (i * (T+1) + t) * 2
  var MODES = bytes(D.robots.modes);                        // robot-major: i * (T+1) + t
  var BPOS = unpack(D.blocks.positions, repeat(T + 1, B));
  var PATHS = unpack(D.paths.points, D.paths.lengths);
  var PATH_START = [0];
  for (var i = 0; i < D.paths.lengths.length; i++) PATH_START.push(PATH_START[i] + D.paths.lengths[i]);
  var GOALS = D.robots.goals;
  var MODE_RGB = D.modes.colors;
  function css(c, a) { return a === undefined ? "rgb(" + c[0] + "," + c[1] + "," + c[2] + ")" : "rgba(" + c[0] + "," + c[1] + "," + c[2] + "," + a + ")"; }
  var C = D.colorsOf;

  // ---- geometry -------------------------------------------------------------------------
  var canvas = document.getElementById("view");
  var ctx = canvas.getContext("2d");
  var dpr = Math.max(1, Math.min(3, window.devicePixelRatio || 1));
  var PAD = 12;
  var bx0 = D.bounds[0], by0 = D.bounds[1], bx1 = D.bounds[2], by1 = D.bounds[3];
  var scale = 1, W = 1, H = 1; // scale: canvas pixels per world unit

  function layout() {
    var avail = Math.max(280, Math.min(window.innerWidth - 340, window.innerHeight - 90, 1100));
    var ext = Math.max(bx1 - bx0, by1 - by0);
    var cssScale = (avail - 2 * PAD) / ext;
    var cw = Math.round((bx1 - bx0) * cssScale + 2 * PAD);
    var ch = Math.round((by1 - by0) * cssScale + 2 * PAD);
    canvas.style.width = cw + "px";
    canvas.style.height = ch + "px";
    W = canvas.width = Math.round(cw * dpr);
    H = canvas.height = Math.round(ch * dpr);
    scale = cssScale * dpr;
  }
  function sx(x) { return (PAD * dpr) + (x - bx0) * scale; }
  function sy(y) { return D.yDown ? (PAD * dpr) + (y - by0) * scale : (PAD * dpr) + (by1 - y) * scale; }
  var radius = 2;

  // ---- still layers ---------------------------------------------------------------------
  function layer() { var c = document.createElement("canvas"); c.width = W; c.height = H; return c; }
  var baseLayer, stillLayer, pathsLayer, fieldLayer;

  function shapePath(g, s) {
    g.beginPath();
    if (s.circle) {
      g.arc(sx(s.circle[0]), sy(s.circle[1]), s.circle[2] * scale, 0, 2 * Math.PI);
    } else if (s.rect) {
      var x0 = sx(s.rect[0]), x1 = sx(s.rect[2]), y0 = sy(s.rect[1]), y1 = sy(s.rect[3]);
      g.rect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0), Math.abs(y1 - y0));
    } else if (s.polygon) {
      s.polygon.forEach(function (p, k) { if (k) g.lineTo(sx(p[0]), sy(p[1])); else g.moveTo(sx(p[0]), sy(p[1])); });
      g.closePath();
    }
  }
  function boundaryPath(g) {
    if (D.boundary === "circle") {
      g.beginPath();
      g.arc(sx(D.circle[0]), sy(D.circle[1]), D.circle[2] * scale, 0, 2 * Math.PI);
    } else {
      g.beginPath();
      g.rect(sx(bx0), Math.min(sy(by0), sy(by1)), (bx1 - bx0) * scale, (by1 - by0) * scale);
    }
  }

  function buildLayers() {
    radius = Math.max(2 * dpr, Math.min(9 * dpr, 0.4 * (D.separation > 0 ? D.separation : 1) * scale));
    baseLayer = layer();
    var g = baseLayer.getContext("2d");
    g.fillStyle = css(C.background);
    g.fillRect(0, 0, W, H);
    if (D.boundary === "circle") {
      g.fillStyle = css(C.outside);
      g.fillRect(sx(bx0), Math.min(sy(by0), sy(by1)), (bx1 - bx0) * scale, (by1 - by0) * scale);
      g.fillStyle = css(C.background);
      boundaryPath(g);
      g.fill();
    }

    stillLayer = layer();
    g = stillLayer.getContext("2d");
    if (D.map) {
      var bits = bytes(D.map.bits), mw = D.map.width, mh = D.map.height;
      g.fillStyle = css(C.obstacle);
      g.beginPath();
      for (var r = 0; r < mh; r++) {
        var c = 0;
        while (c < mw) {
          var k = r * mw + c;
          if (bits[k >> 3] & (1 << (k & 7))) {
            var c0 = c;
            while (c < mw && (bits[(r * mw + c) >> 3] & (1 << ((r * mw + c) & 7)))) c++;
            var x0 = sx(c0 - 0.5), y0 = sy(r - 0.5), y1 = sy(r + 0.5);
            g.rect(x0, Math.min(y0, y1), (c - c0) * scale, scale);
          } else c++;
        }
      }
      g.fill();
    }
    g.fillStyle = css(C.obstacle);
    g.strokeStyle = css(C.ink);
    g.lineWidth = Math.max(0.5, Math.min(1.2, 0.04 * scale));
    D.obstacles.forEach(function (s) { shapePath(g, s); g.fill(); g.stroke(); });
    g.strokeStyle = css(C.planning);
    var dw = Math.max(0.8, Math.min(1.4 * dpr, 0.05 * scale));
    g.lineWidth = dw;
    g.setLineDash([dw * 4, dw * 3]);
    D.planning.forEach(function (s) { shapePath(g, s); g.stroke(); });
    g.setLineDash([]);
    g.strokeStyle = css(C.ink);
    g.lineWidth = Math.max(1, Math.min(2 * dpr, 0.06 * scale));
    boundaryPath(g);
    g.stroke();
    // Goals: small grey squares under the robots.
    g.fillStyle = css(C.trail);
    var gk = Math.max(1, radius * 0.6);
    for (var i = 0; i < N; i++) g.fillRect(sx(GOALS[2 * i]) - gk, sy(GOALS[2 * i + 1]) - gk, 2 * gk, 2 * gk);

    pathsLayer = layer();
    g = pathsLayer.getContext("2d");
    var pw = Math.max(0.6, Math.min(2.4 * dpr, 0.12 * scale));
    g.lineJoin = "round";
    g.lineCap = "round";
    for (i = 0; i < D.paths.lengths.length; i++) {
      var a = PATH_START[i], len = D.paths.lengths[i], split = Math.max(1, Math.min(D.paths.apf[i], len));
      g.strokeStyle = D.robots.colors[i];
      g.globalAlpha = 0.55;
      g.lineWidth = pw * 1.6;
      g.setLineDash([]);
      g.beginPath();
      for (var k2 = 0; k2 < split; k2++) {
        var px = sx(PATHS[2 * (a + k2)]), py = sy(PATHS[2 * (a + k2) + 1]);
        if (k2) g.lineTo(px, py); else g.moveTo(px, py);
      }
      g.stroke();
      if (split < len) {
        g.setLineDash([pw * 3, pw * 2.5]);
        g.globalAlpha = 0.75;
        g.beginPath();
        for (k2 = split - 1; k2 < len; k2++) {
          px = sx(PATHS[2 * (a + k2)]); py = sy(PATHS[2 * (a + k2) + 1]);
          if (k2 > split - 1) g.lineTo(px, py); else g.moveTo(px, py);
        }
        g.stroke();
      }
      var ss = D.paths.ss[i];
      if (ss) {
        g.globalAlpha = 1;
        g.setLineDash([]);
        g.strokeStyle = css(C.ink);
        g.lineWidth = Math.max(1, radius * 0.3);
        var q = radius * 0.8, cx = sx(ss[0]), cy = sy(ss[1]);
        g.beginPath();
        g.moveTo(cx - q, cy - q); g.lineTo(cx + q, cy + q); g.moveTo(cx - q, cy + q); g.lineTo(cx + q, cy - q);
        g.stroke();
      }
    }
    g.globalAlpha = 1;

    fieldLayer = layer();
    g = fieldLayer.getContext("2d");
    var F = D.field, lv = bytes(F.levels), cols = bytes(F.colors);
    var img = document.createElement("canvas");
    img.width = F.nx; img.height = F.ny;
    var ig = img.getContext("2d"), id = ig.createImageData(F.nx, F.ny);
    for (var j = 0; j < F.ny; j++) {
      var row = D.yDown ? j : F.ny - 1 - j; // image row for sample row j
      for (i = 0; i < F.nx; i++) {
        var l = lv[j * F.nx + i], o = (row * F.nx + i) * 4;
        if (l === 255) continue;
        var rgb = l === 254 ? F.obstacle : [cols[3 * l], cols[3 * l + 1], cols[3 * l + 2]];
        id.data[o] = rgb[0]; id.data[o + 1] = rgb[1]; id.data[o + 2] = rgb[2]; id.data[o + 3] = 255;
      }
    }
    ig.putImageData(id, 0, 0);
    g.imageSmoothingEnabled = !D.yDown;
    var fx0 = sx(F.origin[0]), fx1 = sx(F.origin[0] + F.nx * F.step);
    var fy0 = sy(F.origin[1]), fy1 = sy(F.origin[1] + F.ny * F.step);
    g.save();
    boundaryPath(g);
    g.clip();
    g.drawImage(img, fx0, Math.min(fy0, fy1), fx1 - fx0, Math.abs(fy1 - fy0));
    g.restore();
  }

  // ---- state ----------------------------------------------------------------------------
  var t = 0, playing = false, last = 0;
  var el = function (id) { return document.getElementById(id); };
  var slider = el("step"), playBtn = el("play"), speedSel = el("speed");
  var show = { trails: el("trails"), paths: el("paths"), field: el("field"), labels: el("labels") };
  slider.max = String(T);

  function posAt(i, s) { var o = (i * (T + 1) + s) * 2; return [POS[o], POS[o + 1]]; }
  function modeAt(i, tt) {
    var s0 = Math.floor(tt), s = tt > s0 ? Math.min(T, s0 + 1) : s0;
    return MODES[i * (T + 1) + s];
  }
  function lerpPos(i, tt) {
    var s0 = Math.floor(tt), s1 = Math.min(T, s0 + 1), f = tt - s0;
    var o0 = (i * (T + 1) + s0) * 2, o1 = (i * (T + 1) + s1) * 2;
    return [POS[o0] + (POS[o1] - POS[o0]) * f, POS[o0 + 1] + (POS[o1 + 1] - POS[o0 + 1]) * f];
  }
  function blockAt(k, tt) {
    var s0 = Math.floor(tt), s1 = Math.min(T, s0 + 1), f = tt - s0;
    var o0 = (k * (T + 1) + s0) * 2, o1 = (k * (T + 1) + s1) * 2;
    return [BPOS[o0] + (BPOS[o1] - BPOS[o0]) * f, BPOS[o0 + 1] + (BPOS[o1 + 1] - BPOS[o0 + 1]) * f];
  }
  // Violations are sorted by step: the first index with step >= s.
  var V = D.violations;
  function firstViolation(s) {
    var lo = 0, hi = V.length;
    while (lo < hi) { var m = (lo + hi) >> 1; if (V[m].step < s) lo = m + 1; else hi = m; }
    return lo;
  }

  // ---- drawing --------------------------------------------------------------------------
  var TRAIL = 8;
  function draw() {
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(baseLayer, 0, 0);
    if (show.field.checked) ctx.drawImage(fieldLayer, 0, 0);
    ctx.drawImage(stillLayer, 0, 0);
    if (show.paths.checked) ctx.drawImage(pathsLayer, 0, 0);
    var i, p, k;
    if (show.trails.checked && t > 0) {
      ctx.strokeStyle = css(C.trail);
      ctx.lineWidth = Math.max(1, radius * 0.5);
      ctx.lineJoin = "round";
      ctx.lineCap = "round";
      ctx.beginPath();
      var s0 = Math.floor(t), from = Math.max(0, s0 - TRAIL);
      for (i = 0; i < N; i++) {
        var o = (i * (T + 1) + from) * 2;
        ctx.moveTo(sx(POS[o]), sy(POS[o + 1]));
        for (var s = from + 1; s <= s0; s++) { o += 2; ctx.lineTo(sx(POS[o]), sy(POS[o + 1])); }
        p = lerpPos(i, t);
        ctx.lineTo(sx(p[0]), sy(p[1]));
      }
      ctx.stroke();
    }
    ctx.fillStyle = css(C.block);
    for (k = 0; k < B; k++) {
      var c = blockAt(k, t), w = D.blocks.sizes[2 * k], h = D.blocks.sizes[2 * k + 1];
      ctx.fillRect(sx(c[0] - w / 2), Math.min(sy(c[1] - h / 2), sy(c[1] + h / 2)), w * scale, h * scale);
    }
    // Violations within 3 steps of now: a red ring where they happened, solid at their step.
    ctx.strokeStyle = css(C.violation);
    ctx.lineWidth = 2 * dpr;
    var now = Math.round(t);
    for (k = firstViolation(Math.floor(t) - 3); k < V.length && V[k].step <= t + 3; k++) {
      if (!V[k].at) continue;
      ctx.globalAlpha = V[k].step === now ? 1 : 0.3;
      ctx.beginPath();
      ctx.arc(sx(V[k].at[0]), sy(V[k].at[1]), radius * 2.2, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
    if (show.labels.checked && N <= 40) {
      ctx.fillStyle = css(C.ink);
      ctx.font = Math.round(10 * dpr) + "px sans-serif";
      ctx.textBaseline = "bottom";
      for (i = 0; i < N; i++) {
        p = lerpPos(i, t);
        ctx.fillText(D.robots.names[i], sx(p[0]) + radius + 1, sy(p[1]) - radius);
      }
    }
    // Robots, one path per mode.
    var groups = [[], [], [], [], [], []];
    for (i = 0; i < N; i++) groups[modeAt(i, t)].push(i);
    var outline = radius >= 3;
    for (var m = 0; m < groups.length; m++) {
      if (!groups[m].length) continue;
      ctx.beginPath();
      for (var g2 = 0; g2 < groups[m].length; g2++) {
        p = lerpPos(groups[m][g2], t);
        var x = sx(p[0]), y = sy(p[1]);
        ctx.moveTo(x + radius, y);
        ctx.arc(x, y, radius, 0, 2 * Math.PI);
      }
      ctx.fillStyle = css(MODE_RGB[m]);
      ctx.fill();
      if (outline) {
        ctx.strokeStyle = "rgba(0,0,0,0.45)";
        ctx.lineWidth = Math.max(1, dpr * 0.8);
        ctx.stroke();
      }
    }
    var si = Math.round(t);
    el("stepLabel").textContent = "step " + (Number.isInteger(t) ? t : t.toFixed(1)) + " / " + T;
    if (!playing || Number(slider.value) !== Math.floor(t)) slider.value = String(Math.floor(t));
    highlightViolations(si);
  }

  var lastHighlight = -1;
  function highlightViolations(s) {
    if (s === lastHighlight) return;
    lastHighlight = s;
    var items = el("violations").children;
    for (var k = 0; k < items.length; k++) {
      var st = Number(items[k].getAttribute("data-step"));
      items[k].className = Math.abs(st - s) <= 0 ? "now" : "";
    }
  }

  function frame(now) {
    if (!playing) return;
    var dt = last ? (now - last) / 1000 : 0;
    last = now;
    t = Math.min(T, t + dt * Number(speedSel.value));
    draw();
    if (t >= T) { setPlaying(false); return; }
    requestAnimationFrame(frame);
  }
  function setPlaying(on) {
    if (on && t >= T) t = 0;
    playing = on;
    playBtn.textContent = on ? "Pause" : "Play";
    if (on) { last = 0; requestAnimationFrame(frame); }
  }
  function setStep(s) {
    setPlaying(false);
    t = Math.max(0, Math.min(T, Math.round(Number(s))));
    draw();
  }

  // ---- controls and hover -------------------------------------------------------------
  playBtn.addEventListener("click", function () { setPlaying(!playing); });
  slider.addEventListener("input", function () { setStep(slider.value); });
  Object.keys(show).forEach(function (k) { show[k].addEventListener("change", draw); });
  document.addEventListener("keydown", function (e) {
    if (e.target && e.target.tagName === "INPUT" && e.target.type === "range") return;
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === "ArrowRight") setStep(Math.floor(t) + 1);
    else if (e.key === "ArrowLeft") setStep(Math.ceil(t) - 1);
  });
  var tip = el("tip");
  canvas.addEventListener("mousemove", function (e) {
    var rect = canvas.getBoundingClientRect();
    var mx = (e.clientX - rect.left) * (W / rect.width), my = (e.clientY - rect.top) * (H / rect.height);
    var best = -1, bd = Math.max(radius + 4 * dpr, 8 * dpr);
    bd *= bd;
    for (var i = 0; i < N; i++) {
      var p = lerpPos(i, t), dx = sx(p[0]) - mx, dy = sy(p[1]) - my, d = dx * dx + dy * dy;
      if (d < bd) { bd = d; best = i; }
    }
    if (best < 0) { tip.style.display = "none"; return; }
    var s = Math.round(t), name = D.robots.names[best];
    var txt = name + " · " + D.modes.names[modeAt(best, t)] + " · step " + s;
    var hits = [];
    for (var k = firstViolation(s); k < V.length && V[k].step === s; k++) {
      if (V[k].agents.indexOf(name) >= 0) hits.push(V[k].kind);
    }
    if (hits.length) txt += " · " + hits.join(", ");
    tip.textContent = txt;
    tip.style.display = "block";
    tip.style.left = (e.clientX - rect.left + 12) + "px";
    tip.style.top = (e.clientY - rect.top + 12) + "px";
  });
  canvas.addEventListener("mouseleave", function () { tip.style.display = "none"; });

  // ---- text around the canvas -----------------------------------------------------------
  var reached = D.robots.reached.filter(function (r) { return r; }).length;
  el("title").textContent = D.name + ": replay of the online phase";
  el("summary").textContent = N + " robots, " + B + " moving blocks, " + T + " steps, " + reached + "/" + N +
    " reached their goals, " + D.violationCount + " violations (seed " + D.seed + "); field: potential for the goal of " + D.field.robot;
  var ml = el("modeLegend");
  [0, 1, 2, 3, 4].forEach(function (m) {
    var s = document.createElement("span");
    s.className = "legend-item";
    s.innerHTML = '<span class="swatch"></span>';
    s.firstChild.style.background = css(MODE_RGB[m]);
    s.appendChild(document.createTextNode(D.modes.names[m]));
    ml.appendChild(s);
  });
  var bl = document.createElement("span");
  bl.className = "legend-item";
  bl.innerHTML = '<span class="swatch" style="border-radius:0"></span>';
  bl.firstChild.style.background = css(C.block);
  bl.appendChild(document.createTextNode("moving block"));
  ml.appendChild(bl);
  el("pathLegend").textContent = "offline paths: APF solid, A* + B-spline dashed, × = SS (local minimum); grey squares: goals";
  el("violationsTitle").textContent = "violations (" + D.violationCount + ")";
  var list = el("violations"), SHOWN = 500;
  V.slice(0, SHOWN).forEach(function (v) {
    var li = document.createElement("li");
    li.setAttribute("data-step", v.step);
    li.textContent = "step " + v.step + " " + v.kind + " " + v.agents.join(",") +
      (v.distance === null || v.distance === undefined ? "" : " (" + v.distance.toFixed(3) + ")");
    li.addEventListener("click", function () { setStep(v.step); });
    list.appendChild(li);
  });
  if (D.violationCount > SHOWN) el("violationsMore").textContent = "… and " + (D.violationCount - SHOWN) + " more (report.json has them all)";
  if (!D.violationCount) el("violationsMore").textContent = "none: the verifier found no violation";

  // ---- start ------------------------------------------------------------------------------
  layout();
  buildLayers();
  draw();
  window.addEventListener("resize", function () { layout(); buildLayers(); draw(); });

  // A small hook for tests and the curious (the browser test in tests/browser uses it).
  window.catswarmReplay = {
    ready: true,
    steps: T,
    robots: N,
    names: D.robots.names,
    step: function () { return t; },
    setStep: setStep,
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    positions: function (s) { var a = []; for (var i = 0; i < N; i++) a.push(posAt(i, s)); return a; },
    goals: function () { var a = []; for (var i = 0; i < N; i++) a.push([GOALS[2 * i], GOALS[2 * i + 1]]); return a; },
    toScreen: function (x, y) { return [sx(x), sy(y)]; },
    pixel: function (x, y) { return Array.prototype.slice.call(ctx.getImageData(Math.floor(x), Math.floor(y), 1, 1).data); },
    robotPixel: function (i) { var p = lerpPos(i, t); return this.pixel(sx(p[0]), sy(p[1])); },
    modeColor: function (i) { return MODE_RGB[modeAt(i, t)].slice(); },
    mode: function (i) { return D.modes.names[modeAt(i, t)]; },
    background: C.background.slice(),
    canvasSize: function () { return [W, H]; }
  };
})();
