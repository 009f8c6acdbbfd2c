// The study page: asks the API for the participant's screen and answers it; draws the games on a
// canvas as the package's figures do (stratexplain.tasks.maze.draw, tasks.socialnav.draw). The
// maze: one move per key press. Social navigation: while the game runs, one control per 100 ms
// tick from the arrow keys held at that moment.
"use strict";
const KEYS = { ArrowUp: 1, ArrowDown: 2, ArrowLeft: 3, ArrowRight: 4, " ": 0 };
const app = { pid: null, screen: null, board: {}, pending: false, latencies: [], cell: 48,
  held: new Set(), ticker: null, drawTimes: [] };
window.studyLatencies = app.latencies;
window.studyApp = app;
const $ = (id) => document.getElementById(id);

async function api(path, body) {
  const init = body === undefined ? {} : {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) };
  const response = await fetch(path, init);
  let data = {};
  try { data = await response.json(); } catch (e) { data = { error: "no answer from the server" }; }
  if (!response.ok) {
    $("message").textContent = data.error || ("error " + response.status);
    if (data.screen) show(data.screen);
    const err = new Error(data.error); err.status = response.status; throw err;
  }
  $("message").textContent = "";
  return data;
}

function setParticipant(pid) {
  app.pid = pid;
  localStorage.setItem("study.participant", pid);
  const url = new URL(window.location); url.searchParams.set("participant", pid);
  history.replaceState(null, "", url);
}

async function start(pid) {
  const screen = await api("/api/start", { participant: pid || null });
  setParticipant(screen.participant);
  show(screen);
}

function el(tag, attrs = {}, text) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (text !== undefined) node.textContent = text;
  return node;
}

async function show(screen) {
  stopTicker();
  app.screen = screen;
  const main = $("screen");
  main.innerHTML = "";
  main.dataset.kind = screen.kind;
  $("bar").textContent = `Participant ${screen.participant} · screen ${screen.position + 1} of ${screen.of}`;
  if (screen.kind === "consent") {
    main.append(el("h2", {}, "Consent"), el("p", { id: "consent-text" }, screen.text));
    const b = el("button", { id: "agree" }, "I agree");
    b.onclick = async () => show(await api(`/api/participant/${app.pid}/consent`, { position: screen.position, agree: true }));
    main.append(b);
  } else if (screen.kind === "explanation") {
    main.append(el("h2", {}, `Part ${screen.part}`), el("p", { id: "explanation-text" }, screen.text));
    const box = el("div", { id: "explanation" });
    const ex = screen.explanation || {};
    if (ex.media) {
      if (ex.media_kind === "image") box.append(el("img", { src: ex.url, alt: "landmarks of " + ex.name }));
      else { const v = el("video", { src: ex.url, controls: "", autoplay: "", muted: "", loop: "" }); v.muted = true; box.append(v); }
      if (ex.media_kind === "image" && ex.captions) {
        const ol = el("ol", { class: "caption" });
        ex.captions.forEach((c) => ol.append(el("li", {}, c)));
        box.append(ol);
      }
    }
    main.append(box);
    const b = el("button", { id: "next" }, "Next");
    b.onclick = async () => show(await api(`/api/participant/${app.pid}/next`, { position: screen.position }));
    main.append(b);
  } else if (screen.kind === "game") {
    if (!app.board[screen.task]) app.board[screen.task] = await api(`/api/board/${screen.task}`);
    const board = app.board[screen.task];
    if (screen.task === "socialnav") {
      main.append(el("h2", {}, `Part ${screen.part}: game`),
        el("p", {}, "You drive vehicle 1 (blue) to the blue diamond. Hold the up/down arrows to speed up/slow down, left/right to turn. Keep clear of vehicles 2 and 3. The game starts with your first key press; it ends when you are at your goal (after 10 s at the earliest, at 30 s at the latest)."));
      const canvas = el("canvas", { id: "game", width: 560, height: 560, tabindex: "0" });
      main.append(canvas, el("p", { id: "status" }, ""));
      app.view = screen.view;
      drawNav();
      canvas.focus();
      if (app.view.t > 0) startTicker();  // a reload mid-game goes on at once
    } else {
      main.append(el("h2", {}, `Part ${screen.part}: game`),
        el("p", {}, "You are H (blue). Arrow keys move one cell per press; space waits. Collect a jewel each and stand on the two exits."));
      const canvas = el("canvas", { id: "game", width: board.cols * app.cell, height: board.rows * app.cell, tabindex: "0" });
      main.append(canvas, el("p", { id: "status" }, ""));
      app.view = screen.view;
      draw();
      canvas.focus();
    }
  } else if (screen.kind === "questionnaire") {
    main.append(el("h2", {}, "About the game you just played"),
      el("p", {}, `1 = ${screen.anchors[screen.scale[0]]}, ${screen.scale[1]} = ${screen.anchors[screen.scale[1]]}`));
    const form = el("form", { id: "questionnaire" });
    for (const [item, text] of Object.entries(screen.items)) {
      const row = el("div", { class: "item" });
      row.append(el("div", {}, text));
      for (let v = screen.scale[0]; v <= screen.scale[1]; v++) {
        const id = `${item}_${v}`;
        const input = el("input", { type: "radio", name: item, value: String(v), id });
        const label = el("label", { for: id }, String(v));
        row.append(input, label);
      }
      form.append(row);
    }
    const b = el("button", { id: "submit", type: "submit" }, "Submit");
    form.append(b);
    form.onsubmit = async (event) => {
      event.preventDefault();
      const answers = {};
      for (const item of Object.keys(screen.items)) {
        const checked = form.querySelector(`input[name="${item}"]:checked`);
        if (!checked) { $("message").textContent = "Please answer every question."; return; }
        answers[item] = Number(checked.value);
      }
      show(await api(`/api/participant/${app.pid}/answers`, { position: screen.position, answers }));
    };
    main.append(form);
  } else if (screen.kind === "done") {
    main.append(el("h2", { id: "done" }, "Thank you!"), el("p", {}, "You have finished the study."));
    localStorage.removeItem("study.participant");
  }
}

// -- drawing: the colours and shapes of stratexplain.tasks.maze.draw -------------------------
function draw() {
  const canvas = $("game");
  if (!canvas || !app.view) return;
  const b = app.board[app.screen.task], c = b.colors, s = app.cell, ctx = canvas.getContext("2d");
  const [hr, hc, hj, rr, rc, rj] = app.view.state;
  const open = app.view.doors_open;
  for (let r = 0; r < b.rows; r++) for (let q = 0; q < b.cols; q++) {
    ctx.fillStyle = b.walls[r][q] ? c.wall : c.floor;
    ctx.fillRect(q * s, r * s, s, s);
    if (!b.walls[r][q]) { ctx.strokeStyle = c.grid; ctx.lineWidth = 0.5; ctx.strokeRect(q * s, r * s, s, s); }
  }
  const label = (text, r, q, color) => { ctx.fillStyle = color; ctx.font = "10px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "top"; ctx.fillText(text, q * s + 2, r * s + 2); };
  const diamond = (x, y, rad) => { ctx.beginPath(); ctx.moveTo(x, y - rad); ctx.lineTo(x + rad, y); ctx.lineTo(x, y + rad); ctx.lineTo(x - rad, y); ctx.closePath(); ctx.fillStyle = c.jewel; ctx.fill(); ctx.strokeStyle = c.jewel_edge; ctx.lineWidth = 1; ctx.stroke(); };
  for (let i = 0; i < 2; i++) {
    const [er, ec] = b.exits[i];
    ctx.fillStyle = c.exit; ctx.fillRect(ec * s, er * s, s, s); label(`E${i + 1}`, er, ec, "#2f6b32");
    const [br, bc] = b.buttons[i];
    ctx.fillStyle = open[i] ? c.button_pressed : c.button;
    ctx.fillRect(bc * s + 0.16 * s, br * s + 0.16 * s, 0.68 * s, 0.68 * s); label(`B${i + 1}`, br, bc, "#333");
    const [dr, dc] = b.doors[i];
    const across = !b.walls[dr - 1][dc] && !b.walls[dr + 1][dc];
    ctx.strokeStyle = c.door; ctx.fillStyle = c.door;
    if (open[i]) { ctx.setLineDash([4, 3]); ctx.lineWidth = 1.5; ctx.strokeRect(dc * s + 0.05 * s, dr * s + 0.05 * s, 0.9 * s, 0.9 * s); ctx.setLineDash([]); }
    else if (across) ctx.fillRect(dc * s, dr * s + 0.32 * s, s, 0.36 * s);
    else ctx.fillRect(dc * s + 0.32 * s, dr * s, 0.36 * s, s);
    label(`D${i + 1}`, dr, dc, c.door);
    const held = hj === i + 1 || rj === i + 1;
    const [jr, jc] = b.jewels[i];
    if (!held) diamond(jc * s + s / 2, jr * s + s / 2, 0.32 * s);
    label(`J${i + 1}`, jr, jc, c.jewel_edge);
  }
  for (const [name, r, q, jewel] of [["H", hr, hc, hj], ["R", rr, rc, rj]]) {
    const x = q * s + s / 2, y = r * s + s / 2;
    ctx.beginPath(); ctx.arc(x, y, 0.36 * s, 0, 2 * Math.PI); ctx.fillStyle = c[name]; ctx.fill();
    ctx.strokeStyle = "white"; ctx.lineWidth = 1.5; ctx.stroke();
    ctx.fillStyle = "white"; ctx.font = "bold 15px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.fillText(name, x, y);
    if (jewel) diamond(x + 0.27 * s, y - 0.27 * s, 0.2 * s);
  }
  const status = $("status");
  if (status) status.textContent = `Step ${app.view.t} of at most ${app.view.max_steps}`;
}

async function move(action, pressedAt) {
  const screen = app.screen;
  app.pending = true;
  try {
    const reply = await api(`/api/participant/${app.pid}/step`,
      { game: screen.game, t: app.view.t, action, client_time: Date.now() });
    app.view = reply.view;
    draw();
    await new Promise((resolve) => requestAnimationFrame(() => resolve()));
    app.latencies.push(performance.now() - pressedAt);
    if (reply.screen) { await new Promise((r) => setTimeout(r, 400)); show(reply.screen); }
  } catch (e) {
    if (e.status === 503) { /* not recorded: the same move may be pressed again */ }
  } finally { app.pending = false; }
}

// -- social navigation: the picture of stratexplain.tasks.socialnav.draw.draw_state --------------
function drawNav() {
  const canvas = $("game");
  if (!canvas || !app.view) return;
  const started = performance.now();
  const b = app.board.socialnav, ctx = canvas.getContext("2d");
  const [x0, x1, y0, y1] = b.extent, W = canvas.width, H = canvas.height;
  const m = 40, sx = (W - 2 * m) / (x1 - x0), sy = (H - 2 * m) / (y1 - y0);
  const px = (x) => m + (x - x0) * sx, py = (y) => H - m - (y - y0) * sy;
  ctx.fillStyle = "white"; ctx.fillRect(0, 0, W, H);
  ctx.strokeStyle = "#333"; ctx.lineWidth = 1; ctx.strokeRect(m, m, W - 2 * m, H - 2 * m);
  ctx.fillStyle = "#333"; ctx.font = "12px sans-serif"; ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (let v = Math.ceil(x0); v <= x1; v += 2) { ctx.fillText(String(v), px(v), H - m + 4); ctx.beginPath(); ctx.moveTo(px(v), H - m); ctx.lineTo(px(v), H - m + 3); ctx.stroke(); }
  ctx.fillText("x (m)", W / 2, H - 18);
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (let v = Math.ceil(y0); v <= y1; v += 2) { ctx.fillText(String(v), m - 6, py(v)); ctx.beginPath(); ctx.moveTo(m - 3, py(v)); ctx.lineTo(m, py(v)); ctx.stroke(); }
  ctx.save(); ctx.translate(12, H / 2); ctx.rotate(-Math.PI / 2); ctx.textAlign = "center"; ctx.fillText("y (m)", 0, 0); ctx.restore();
  // the goal radius of agent 1, the goals as diamonds (markers of draw._goals)
  const [gx, gy] = b.goals[b.human];
  ctx.setLineDash([4, 3]); ctx.strokeStyle = b.colors[b.agents[b.human]]; ctx.beginPath();
  ctx.ellipse(px(gx), py(gy), b.goal_radius * sx, b.goal_radius * sy, 0, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
  b.goals.forEach(([x, y], i) => {
    const r = 8; ctx.beginPath(); ctx.moveTo(px(x), py(y) - r); ctx.lineTo(px(x) + r, py(y)); ctx.lineTo(px(x), py(y) + r); ctx.lineTo(px(x) - r, py(y)); ctx.closePath();
    ctx.fillStyle = b.colors[b.agents[i]]; ctx.fill(); ctx.strokeStyle = "black"; ctx.lineWidth = 0.8; ctx.stroke();
  });
  // the agents as triangles along their headings, their numbers beside them (draw._triangle, _name)
  const s = app.view.state;
  b.agents.forEach((agent, i) => {
    const x = px(s[4 * i]), y = py(s[4 * i + 1]), psi = s[4 * i + 3], r = 11;
    ctx.beginPath();
    for (let k = 0; k < 3; k++) {
      const a = psi + k * 2 * Math.PI / 3;
      const X = x + r * Math.cos(a), Y = y - r * Math.sin(a);
      if (k === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y);
    }
    ctx.closePath(); ctx.fillStyle = b.colors[agent]; ctx.fill(); ctx.strokeStyle = "black"; ctx.lineWidth = 0.8; ctx.stroke();
    ctx.fillStyle = b.colors[agent]; ctx.font = "bold 13px sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "bottom";
    ctx.fillText(agent + (i === b.human ? " (you)" : ""), x + 9, y - 5);
  });
  const status = $("status");
  if (status) {
    const v = s[4 * b.human + 2];
    status.textContent = `Time ${(app.view.t * b.dt).toFixed(1)} s (at most ${(app.view.max_steps * b.dt).toFixed(0)} s) · your speed ${v.toFixed(2)} m/s` +
      (app.view.success ? " · goal reached" : "") + (app.view.t === 0 ? " · press an arrow key to start" : "");
  }
  app.drawTimes.push(performance.now() - started);
}

function navControl() {
  const k = app.board.socialnav.keys;
  const a = (app.held.has("ArrowUp") ? k.acceleration : 0) - (app.held.has("ArrowDown") ? k.acceleration : 0);
  const w = (app.held.has("ArrowLeft") ? k.turn_rate : 0) - (app.held.has("ArrowRight") ? k.turn_rate : 0);
  return [a, w];
}

async function navTick() {
  if (app.pending || !app.view || app.view.done || !app.screen || app.screen.kind !== "game") return;
  const screen = app.screen, started = performance.now();
  app.pending = true;
  try {
    const reply = await api(`/api/participant/${app.pid}/step`,
      { game: screen.game, t: app.view.t, action: navControl(), client_time: Date.now() });
    app.view = reply.view;
    drawNav();
    await new Promise((resolve) => requestAnimationFrame(() => resolve()));
    app.latencies.push(performance.now() - started);
    if (reply.screen) { stopTicker(); await new Promise((r) => setTimeout(r, 600)); show(reply.screen); }
  } catch (e) {
    if (e.status !== 503) stopTicker();
  } finally { app.pending = false; }
}

function startTicker() {
  if (app.ticker === null) app.ticker = setInterval(navTick, app.board.socialnav.dt * 1000);
}
function stopTicker() {
  if (app.ticker !== null) { clearInterval(app.ticker); app.ticker = null; }
}

document.addEventListener("keyup", (event) => { app.held.delete(event.key); });
window.addEventListener("blur", () => app.held.clear());

document.addEventListener("keydown", (event) => {
  if (!app.screen || app.screen.kind !== "game" || !(event.key in KEYS)) return;
  event.preventDefault();
  if (app.screen.task === "socialnav") {
    app.held.add(event.key);
    if (!app.view.done) startTicker();
    return;
  }
  if (event.repeat || app.pending || app.view.done) return;
  move(KEYS[event.key], performance.now());
});

window.addEventListener("load", () => {
  const fromUrl = new URL(window.location).searchParams.get("participant");
  const saved = fromUrl || localStorage.getItem("study.participant");
  $("start").onclick = () => start($("pid").value.trim()).catch(() => {});
  if (saved) { $("pid").value = saved; start(saved).catch(() => {}); }
});
