// Top-view animation of report.html. Data: window.REPORT_DATA (see report/src/anim.rs).
// With the URL hash #autoplay the page presses play itself; <body data-frame> tracks the frame
// shown and data-errors counts uncaught errors (hook in report/src/html.rs, read by the headless
// browser test).
(function () {
  "use strict";
  var body = document.body;
  var D = window.REPORT_DATA;
  var canvas = document.getElementById("anim-canvas");
  if (!D || !canvas) { return; }
  var ctx = canvas.getContext("2d");
  var play = document.getElementById("anim-play");
  var slider = document.getElementById("anim-slider");
  var timeLabel = document.getElementById("anim-time");
  var speed = document.getElementById("anim-speed");
  var n = D.t.length, frame = 0, timer = null, TRAIL = 3 * D.fps;
  var W = canvas.width, H = canvas.height, PAD = 50, BAR = 90;
  slider.max = String(Math.max(0, n - 1));

  function extent() {
    var xs = [], ys = [];
    function add(p) { for (var k = 0; k < p.x.length; k++) { if (p.x[k] !== null && p.y[k] !== null) { xs.push(p.x[k]); ys.push(p.y[k]); } } }
    add(D.leader);
    D.agents.forEach(function (a) { add(a.pos); add(a.desired); });
    var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs), y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
    var s = Math.max((x1 - x0) / (W - 2 * PAD - BAR), (y1 - y0) / (H - 2 * PAD), 1e-9);
    return { s: s, cx: (x0 + x1) / 2, cy: (y0 + y1) / 2 };
  }
  var E = extent();
  function px(x) { return PAD + (W - 2 * PAD - BAR) / 2 + (x - E.cx) / E.s; }
  function py(y) { return H / 2 - (y - E.cy) / E.s; }

  var vals = [];
  D.edges.forEach(function (e) { e.v.forEach(function (v) { if (v !== null) { vals.push(v); } }); });
  var vLo = D.edgeValue === "health" ? 0 : Math.min.apply(null, vals.length ? vals : [0]);
  var vHi = D.edgeValue === "health" ? 1 : Math.max.apply(null, vals.length ? vals : [1]);
  if (vHi - vLo < 1e-9) { vLo -= 0.5; vHi += 0.5; }
  function colourOf(v) {
    // Low values red, high values blue, through grey.
    var f = vHi > vLo ? Math.max(0, Math.min(1, (v - vLo) / (vHi - vLo))) : 1;
    var r = f < 0.5 ? 215 : Math.round(215 - (f - 0.5) * 2 * 175);
    var g = f < 0.5 ? Math.round(48 + f * 2 * 120) : Math.round(168 - (f - 0.5) * 2 * 68);
    var b = f < 0.5 ? Math.round(39 + f * 2 * 130) : Math.round(169 + (f - 0.5) * 2 * 60);
    return "rgb(" + r + "," + g + "," + b + ")";
  }
  function position(id, k) {
    var p = id === 0 ? D.leader : D.agents[id - 1].pos;
    return [px(p.x[k]), py(p.y[k])];
  }
  function near(list, k) { for (var i = 0; i < list.length; i++) { if (Math.abs(list[i] - k) < 1) { return true; } } return false; }

  function arrow(a, b, colour, dash) {
    var dx = b[0] - a[0], dy = b[1] - a[1], len = Math.sqrt(dx * dx + dy * dy);
    if (len < 20) { return; }
    var ux = dx / len, uy = dy / len, s = [a[0] + ux * 10, a[1] + uy * 10], e = [b[0] - ux * 11, b[1] - uy * 11];
    ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = 2.5; ctx.setLineDash(dash);
    ctx.beginPath(); ctx.moveTo(s[0], s[1]); ctx.lineTo(e[0], e[1]); ctx.stroke(); ctx.setLineDash([]);
    ctx.beginPath(); ctx.moveTo(e[0], e[1]);
    ctx.lineTo(e[0] - ux * 10 - uy * 5, e[1] - uy * 10 + ux * 5); ctx.lineTo(e[0] - ux * 10 + uy * 5, e[1] - uy * 10 - ux * 5);
    ctx.closePath(); ctx.fill();
  }

  function drawTrails(k) {
    var from = Math.max(0, k - TRAIL);
    D.agents.forEach(function (a) {
      ctx.strokeStyle = a.color; ctx.globalAlpha = 0.45; ctx.lineWidth = 1.5; ctx.beginPath();
      for (var j = from; j <= k; j++) { var p = position(a.id, j); if (j === from) { ctx.moveTo(p[0], p[1]); } else { ctx.lineTo(p[0], p[1]); } }
      ctx.stroke(); ctx.globalAlpha = 1;
    });
    ctx.strokeStyle = "#888"; ctx.setLineDash([6, 4]); ctx.beginPath();
    for (var j = from; j <= k; j++) { var p = position(0, j); if (j === from) { ctx.moveTo(p[0], p[1]); } else { ctx.lineTo(p[0], p[1]); } }
    ctx.stroke(); ctx.setLineDash([]);
  }

  function drawBodies(k) {
    D.agents.forEach(function (a) {
      ctx.strokeStyle = a.color; ctx.lineWidth = 2; ctx.beginPath();
      ctx.arc(px(a.desired.x[k]), py(a.desired.y[k]), 9, 0, 2 * Math.PI); ctx.stroke();
    });
    D.agents.forEach(function (a) {
      var p = position(a.id, k);
      ctx.fillStyle = a.color; ctx.beginPath(); ctx.arc(p[0], p[1], 9, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "#fff"; ctx.font = "bold 11px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
      ctx.fillText(String(a.id), p[0], p[1] + 0.5);
    });
    var l = position(0, k);
    ctx.fillStyle = "#808080"; ctx.beginPath();
    ctx.moveTo(l[0], l[1] - 11); ctx.lineTo(l[0] + 11, l[1]); ctx.lineTo(l[0], l[1] + 11); ctx.lineTo(l[0] - 11, l[1]); ctx.closePath(); ctx.fill();
    ctx.fillStyle = "#333"; ctx.font = "12px sans-serif"; ctx.textAlign = "left"; ctx.fillText("leader", l[0] + 14, l[1] + 14);
  }

  function drawLegend() {
    var x = W - BAR + 20, y0 = PAD, h = H - 2 * PAD;
    for (var i = 0; i <= 50; i++) { ctx.fillStyle = colourOf(vHi - (vHi - vLo) * i / 50); ctx.fillRect(x, y0 + h * i / 51, 16, h / 51 + 1); }
    ctx.fillStyle = "#333"; ctx.font = "12px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
    ctx.fillText(vHi.toFixed(2), x + 20, y0); ctx.fillText(vLo.toFixed(2), x + 20, y0 + h);
    ctx.save(); ctx.translate(x - 8, y0 + h / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center"; ctx.fillText("link " + D.edgeValue, 0, 0); ctx.restore();
  }

  function draw(k) {
    ctx.clearRect(0, 0, W, H); ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    ctx.strokeStyle = "#ccc"; ctx.lineWidth = 1; ctx.strokeRect(PAD - 20, PAD - 30, W - 2 * PAD - BAR + 40, H - 2 * PAD + 50);
    drawTrails(k);
    D.edges.forEach(function (e) {
      var dropped = near(e.drops, k), corrupt = near(e.corrupt, k);
      var colour = dropped ? "#dc1e1e" : corrupt ? "#000" : colourOf(e.v[k]);
      arrow(position(e.from, k), position(e.to, k), colour, dropped || corrupt ? [5, 4] : []);
    });
    drawBodies(k);
    drawLegend();
    ctx.fillStyle = "#333"; ctx.font = "13px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "alphabetic";
    ctx.fillText("x: " + D.axes[0] + "   y: " + D.axes[1], PAD - 14, H - 12);
    timeLabel.textContent = "t = " + D.t[k].toFixed(2) + " s";
    slider.value = String(k);
    body.dataset.frame = String(k);
  }

  function stop() { if (timer !== null) { clearInterval(timer); timer = null; } play.textContent = "▶ Play"; }
  function start() {
    if (frame >= n - 1) { frame = 0; }
    stop();
    play.textContent = "❚❚ Pause";
    timer = setInterval(function () {
      if (frame >= n - 1) { stop(); return; }
      frame += 1; draw(frame);
    }, 1000 / (D.fps * Number(speed.value)));
  }
  play.addEventListener("click", function () { if (timer === null) { start(); } else { stop(); } });
  slider.addEventListener("input", function () { frame = Number(slider.value); draw(frame); });
  speed.addEventListener("change", function () { if (timer !== null) { start(); } });
  draw(0);
  if (window.location.hash === "#autoplay") { play.click(); }
})();
