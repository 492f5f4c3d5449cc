"use strict";
// The pentsim cycle report page. Reads the JSON blob in #data (pentsim/report/html.py
// page_data) and draws: the source, the per-instruction tables by region, the U/V timeline
// (only the clocks on screen), the reasons behind each stall, and the step mode.
(function () {
  const DATA = JSON.parse(document.getElementById("data").textContent);
  const MODE = document.body.dataset.mode;
  const $ = (id) => document.getElementById(id);
  const esc = (s) => String(s).replace(/[&<>"]/g,
    (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
  const LEFT = 34; // pixels before clock 0: the lane labels
  const ZOOMS = [4, 8, 12, 18, 26, 36, 50];
  const INSTR = 0, P = 1, CLOCK = 2, DUR = 3, PARTNER = 4, STALLS = 5, ALONE = 6;

  function lowerBound(n, pred) { // first index in [0, n) with pred(i) true (pred monotone)
    let lo = 0, hi = n;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (pred(mid)) hi = mid; else lo = mid + 1; }
    return lo;
  }

  // ---- one run, prepared for drawing ---------------------------------------------------
  function prepare(d) {
    const iss = d.issues, n = iss.length;
    let maxDur = 1;
    for (const i of iss) if (i[DUR] > maxDur) maxDur = i[DUR];
    const blocks = []; // the stall clocks before each slot, laid out in the stalled lane
    for (let k = 0; k < n; k++) {
      if (iss[k][P] !== "U") continue;
      const members = iss[k][PARTNER] === k + 1 ? [k, k + 1] : [k];
      let total = 0;
      for (const m of members) for (const s of iss[m][STALLS]) total += s[1];
      let t = iss[k][CLOCK] - total;
      for (const m of members) {
        iss[m][STALLS].forEach((s, si) => {
          blocks.push({ k: m, si, from: t, to: t + s[1] }); t += s[1];
        });
      }
    }
    let maxBlock = 1;
    for (const b of blocks) maxBlock = Math.max(maxBlock, b.to - b.from);
    const bands = d.regions.slice(1).map((r, i) => {
      const list = r.executions.map((e, ei) => ({
        ri: i + 1, ei, from: iss[e.span[0]][CLOCK],
        to: e.span[1] < n ? iss[e.span[1]][CLOCK] : d.run.clocks,
      }));
      let longest = 1;
      for (const b of list) longest = Math.max(longest, b.to - b.from);
      return { list, longest };
    });
    const byLine = new Map(); // "file:line" -> static instruction indices
    d.instrs.forEach((ins, i) => {
      const key = ins[1] + ":" + ins[2];
      if (!byLine.has(key)) byLine.set(key, []);
      byLine.get(key).push(i);
    });
    const lastStep = new Map(); // static instruction -> its last step
    iss.forEach((i, k) => lastStep.set(i[INSTR], k));
    return { d, iss, n, maxDur, blocks, maxBlock, bands, byLine, lastStep, end: d.run.clocks };
  }

  // ---- words about an instruction and a stall (all from the data) ----------------------
  function where(R, i) {
    const ins = R.d.instrs[i], f = R.d.files[ins[1]];
    return (f ? f.name : "?") + ":" + ins[2];
  }
  function instrText(R, i) { return R.d.instrs[i][3]; }
  function stepLink(R, k, text) {
    if (k < 0 || k >= R.n) return esc(text || "");
    const i = R.iss[k][INSTR];
    return `<a class="jump" data-goto="${k}">${esc(where(R, i))} ${esc(instrText(R, i))}</a>`;
  }
  function color(R, code) { return (R.d.codes[code] || { color: "#777" }).color; }
  function rulesHtml(R, code) {
    const c = R.d.codes[code];
    if (!c || !c.rules.length) return "";
    const one = c.rules.length === 1;
    return c.rules.map((name) => {
      const r = R.d.rules[name];
      return `<div class="rule">${one ? "rule" : "one of"} <code class="rname">${esc(name)}</code>: ` +
        `${esc(r ? r.summary : "")} <span class="cite">(source: ${esc(r ? r.source : "?")})</span></div>`;
    }).join("");
  }
  function stallHtml(R, k, si, links) {
    const s = R.iss[k][STALLS][si];
    const dep = s[3] >= 0 ? `<div>waited on: ${links ? stepLink(R, s[3]) :
      esc(where(R, R.iss[s[3]][INSTR]) + " " + instrText(R, R.iss[s[3]][INSTR]))}</div>` : "";
    return `<div class="stallbox" style="border-color:${color(R, s[0])}">` +
      `<span class="code">${esc(s[0])}</span>: waited ${s[1]} clock${s[1] === 1 ? "" : "s"}, ` +
      `${esc(R.d.strings[s[2]])}${dep}${rulesHtml(R, s[0])}</div>`;
  }
  function issueHtml(R, k, links) {
    const it = R.iss[k], i = it[INSTR];
    const partner = it[PARTNER] >= 0 ? `, paired with ${links ? stepLink(R, it[PARTNER]) :
      esc(where(R, R.iss[it[PARTNER]][INSTR]))}` : ", alone";
    let out = `<div class="instr">${esc(instrText(R, i))}</div>` +
      `<div>${esc(where(R, i))} · ${R.d.instrs[i][0].toString(16).toUpperCase().padStart(8, "0")}` +
      ` · step ${k + 1} of ${R.n}</div>` +
      `<div>issued at clock ${it[CLOCK]} in the <b class="pipe-${it[P]}">${it[P]}</b> pipe${partner};` +
      ` its slot takes ${it[DUR]} clock${it[DUR] === 1 ? "" : "s"}</div>`;
    if (!it[STALLS].length) out += `<div class="hint">no stall before it</div>`;
    it[STALLS].forEach((_, si) => { out += stallHtml(R, k, si, links); });
    if (it[ALONE] >= 0) {
      out += `<div class="stallbox" style="border-color:#999"><span class="code">no pair</span>: ` +
        `the next instruction${k + 1 < R.n ? " (" + (links ? stepLink(R, k + 1) :
          esc(where(R, R.iss[k + 1][INSTR]))) + ")" : ""} did not go into V with it: ` +
        `${esc(R.d.strings[it[ALONE]])}</div>`;
    }
    return out;
  }
  function depsOf(R, k) {
    const out = new Set();
    if (k < 0) return out;
    for (const s of R.iss[k][STALLS]) if (s[3] >= 0) out.add(s[3]);
    if (R.iss[k][ALONE] >= 0 && k + 1 < R.n) out.add(k + 1);
    return out;
  }

  // ---- the timeline: lanes for one or more runs, drawn only where visible -------------
  function Timeline(tracks, hooks) {
    const outer = $("timeline"), inner = $("timeline-inner");
    let zoom = 5, W = ZOOMS[zoom];
    let y = 16;
    for (const t of tracks) {
      t.bandTop = y; y += 13 * t.R.bands.length;
      t.uTop = y; y += 34; t.vTop = y; y += 34 + 6;
    }
    const height = y;
    const end = Math.max(...tracks.map((t) => t.R.end)) + 2;
    const state = { sel: -1, selTrack: 0, deps: new Set(), cursor: null, picked: null };
    inner.style.height = height + "px";
    outer.style.height = (height + 18) + "px";

    function x(c) { return LEFT + c * W; }
    function render() {
      inner.style.width = (LEFT + end * W + 20) + "px";
      const c0 = Math.floor((outer.scrollLeft - LEFT) / W) - 1;
      const c1 = Math.ceil((outer.scrollLeft + outer.clientWidth - LEFT) / W) + 1;
      const h = [];
      let every = 1;
      for (const e of [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000]) {
        every = e; if (e * W >= 34) break;
      }
      for (let c = Math.max(0, c0 - (c0 % every)); c <= Math.min(c1, end); c += every) {
        h.push(`<div class="tick" style="left:${x(c)}px"><span>${c}</span></div>`);
      }
      tracks.forEach((t, ti) => {
        const R = t.R;
        h.push(`<div class="lane" style="top:${t.uTop}px;width:100%;height:0"></div>` +
               `<div class="lane" style="top:${t.vTop}px;width:100%;height:0"></div>`);
        R.bands.forEach((b, bi) => {
          const first = lowerBound(b.list.length, (i) => b.list[i].from >= c0 - b.longest);
          for (let i = first; i < b.list.length && b.list[i].from <= c1; i++) {
            const e = b.list[i];
            if (e.to < c0) continue;
            const picked = state.picked && state.picked[0] === e.ri && state.picked[1] === e.ei;
            h.push(`<div class="band${picked ? " picked" : ""}" data-track="${ti}" data-region="${e.ri}" ` +
              `data-exec="${e.ei}" style="left:${x(e.from)}px;width:${Math.max(2, (e.to - e.from) * W - 1)}px;` +
              `top:${t.bandTop + 13 * bi + 1}px" title="${esc(R.d.regions[e.ri].name)} #${e.ei + 1}">` +
              `${W * (e.to - e.from) > 60 ? esc(R.d.regions[e.ri].name) + " #" + (e.ei + 1) : ""}</div>`);
          }
        });
        const iss = R.iss;
        const first = lowerBound(R.n, (k) => iss[k][CLOCK] >= c0 - R.maxDur);
        for (let k = first; k < R.n && iss[k][CLOCK] <= c1; k++) {
          const it = iss[k];
          const top = it[P] === "U" ? t.uTop : t.vTop;
          const wide = W * it[DUR];
          let cls = "box " + it[P].toLowerCase();
          if (t.marks && t.marks.has(k)) cls += " " + t.marks.get(k);
          const label = wide >= 24 ? esc(instrText(R, it[INSTR]).split(" ")[0]) +
            `<small>${R.d.instrs[it[INSTR]][2]}</small>` : "";
          h.push(`<div class="${cls}" data-track="${ti}" data-step="${k}" style="left:${x(it[CLOCK]) + 1}px;` +
            `width:${Math.max(2, wide - 2)}px;top:${top + 2}px;height:30px">${label}</div>`);
        }
        const bl = R.blocks;
        const b0 = lowerBound(bl.length, (i) => bl[i].from >= c0 - R.maxBlock);
        for (let i = b0; i < bl.length && bl[i].from <= c1; i++) {
          const b = bl[i], s = iss[b.k][STALLS][b.si];
          const top = iss[b.k][P] === "U" ? t.uTop : t.vTop;
          h.push(`<div class="stall" data-track="${ti}" data-step="${b.k}" data-stall="${b.si}" ` +
            `style="left:${x(b.from) + 1}px;width:${Math.max(2, (b.to - b.from) * W - 2)}px;top:${top + 6}px;` +
            `height:22px;background-color:${color(R, s[0])}"></div>`);
        }
        h.push(`<div class="lane-label"><span style="top:${t.uTop + 2}px">${t.prefix}U</span>` +
          `<span style="top:${t.vTop + 2}px">${t.prefix}V</span></div>`);
      });
      if (state.cursor !== null && state.cursor >= 0) {
        h.push(`<div class="cursor" style="left:${x(state.cursor)}px;width:${W}px"></div>`);
      }
      inner.innerHTML = h.join("");
      mark();
    }
    function mark() {
      for (const el of inner.querySelectorAll("[data-step]")) {
        const k = +el.dataset.step, ti = +el.dataset.track;
        const mine = ti === state.selTrack;
        el.classList.toggle("sel", mine && k === state.sel && !el.dataset.stall);
        el.classList.toggle("dep", mine && state.deps.has(k) && !el.dataset.stall);
      }
    }
    function show(clock) { // scroll so that `clock` is on screen
      const px = x(clock), left = outer.scrollLeft, w = outer.clientWidth;
      if (px < left + 40 || px > left + w - 80) outer.scrollLeft = Math.max(0, px - w / 3);
    }
    let pending = false;
    outer.addEventListener("scroll", () => {
      if (!pending) { pending = true; requestAnimationFrame(() => { pending = false; render(); }); }
    });
    window.addEventListener("resize", render);
    function setZoom(z) {
      const mid = (outer.scrollLeft + outer.clientWidth / 2 - LEFT) / W;
      zoom = Math.max(0, Math.min(ZOOMS.length - 1, z)); W = ZOOMS[zoom];
      render(); outer.scrollLeft = Math.max(0, LEFT + mid * W - outer.clientWidth / 2); render();
    }
    $("zoom-in").onclick = () => setZoom(zoom + 1);
    $("zoom-out").onclick = () => setZoom(zoom - 1);
    inner.addEventListener("mousemove", (ev) => {
      const el = ev.target.closest("[data-step],[data-region]");
      if (!el) { hooks.leave(); return; }
      const t = tracks[+el.dataset.track];
      if (el.dataset.region) hooks.hoverBand(t, +el.dataset.region, +el.dataset.exec, ev);
      else hooks.hover(t, +el.dataset.step, el.dataset.stall !== undefined ? +el.dataset.stall : -1, ev);
    });
    inner.addEventListener("mouseleave", () => hooks.leave());
    inner.addEventListener("click", (ev) => {
      const el = ev.target.closest("[data-step],[data-region]");
      if (!el) return;
      const t = tracks[+el.dataset.track];
      if (el.dataset.region) hooks.pickExecution(+el.dataset.region, +el.dataset.exec);
      else hooks.click(t, +el.dataset.step);
    });
    return { state, render, mark, show, get W() { return W; } };
  }

  // ---- the tooltip ---------------------------------------------------------------------
  const tip = $("tip");
  function showTip(html, ev) {
    tip.innerHTML = html; tip.hidden = false;
    const w = tip.offsetWidth, h = tip.offsetHeight;
    let left = ev.clientX + 14, top = ev.clientY + 14;
    if (left + w > window.innerWidth - 4) left = Math.max(4, ev.clientX - w - 14);
    if (top + h > window.innerHeight - 4) top = Math.max(4, ev.clientY - h - 14);
    tip.style.left = left + "px"; tip.style.top = top + "px";
  }
  function hideTip() { tip.hidden = true; }

  function legend(R) {
    const used = {};
    for (const it of R.iss) for (const s of it[STALLS]) used[s[0]] = (used[s[0]] || 0) + s[1];
    const codes = Object.keys(R.d.codes);
    return codes.map((c) => `<span class="chip${used[c] ? "" : " hint"}" title="${esc(
      R.d.codes[c].rules.join(", "))}"><span class="swatch" style="background-color:${color(R, c)}"></span>` +
      `${esc(c)}${used[c] ? " " + used[c] : ""}</span>`).join("") +
      `<span class="chip"><span class="swatch" style="background:var(--u);border:1px solid var(--u-edge)"></span>U pipe</span>` +
      `<span class="chip"><span class="swatch" style="background:var(--v);border:1px solid var(--v-edge)"></span>V pipe</span>`;
  }
  function configText(d) {
    const r = d.run;
    return `<b>${esc(r.cpu.toUpperCase())}</b> · <b>${esc(r.model)}</b> model · ` +
      `<b>${r.warm ? "warm" : "cold"}</b> (${r.warm ? "--warm: the second call is timed" :
        "first call: cold caches, empty BTB"}) · ` +
      (r.disabled.length ? `rules off (--no): <b>${r.disabled.map(esc).join(", ")}</b>` : "every rule on") +
      (r.entry ? ` · entry ${esc(r.entry)}` : "");
  }
  function summaryText(s) {
    const per = s.executions > 1 ? ` (${(s.clocks / s.executions).toFixed(1)} each)` : "";
    return `${s.instructions} instructions · ${s.clocks} clocks${per} · CPI ${s.cpi.toFixed(3)} · ` +
      `pairing ${s.pairing_pct.toFixed(1)}% (${s.paired} paired)`;
  }

  // ---- the report page -----------------------------------------------------------------
  function reportPage() {
    const R = prepare(DATA);
    const d = DATA;
    $("title").textContent = d.title;
    $("config").innerHTML = configText(d);
    $("totals").innerHTML = "whole run: " + summaryText(d.regions[0].total) +
      (d.run.warnings.length ? ` · <span style="color:#b00">warnings: ${d.run.warnings.map(esc).join("; ")}</span>` : "");
    $("legend").innerHTML = legend(R);
    const track = { R, prefix: "" };
    const cursor = { k: -1, clock: -1, changed: new Set(), prev: -1 };
    const picked = {}; // region index -> execution index (or -1: totals)
    const tl = Timeline([track], {
      hover(t, k, si, ev) {
        showTip(si >= 0 ? `<div class="instr">${esc(instrText(R, R.iss[k][INSTR]))}</div>` +
          stallHtml(R, k, si, false) : issueHtml(R, k, false), ev);
        highlight(k, true);
      },
      hoverBand(t, ri, ei, ev) {
        const e = d.regions[ri].executions[ei];
        showTip(`<b>${esc(d.regions[ri].name)}</b> execution ${ei + 1} of ${d.regions[ri].executions.length}<br>` +
          summaryText(e) + "<br><span class='hint'>click to show it in its table</span>", ev);
      },
      leave() { hideTip(); highlight(tl.state.sel, false); },
      click(t, k) { moveTo(k, null); },
      pickExecution(ri, ei) { pickExecution(ri, ei, true); },
    });

    // -- highlighting: timeline, tables, source
    function highlight(k, transient) {
      tl.state.deps = depsOf(R, k);
      if (!transient) tl.state.sel = k;
      const shown = transient ? k : tl.state.sel;
      tl.mark();
      const selInstr = shown >= 0 ? R.iss[shown][INSTR] : -1;
      const depInstr = new Set([...tl.state.deps].map((j) => R.iss[j][INSTR]));
      for (const tr of document.querySelectorAll("#regions tr[data-step]")) {
        const j = +tr.dataset.step;
        tr.classList.toggle("sel", j === shown); tr.classList.toggle("dep", tl.state.deps.has(j));
      }
      for (const tr of document.querySelectorAll("#regions tr[data-instr]")) {
        const i = +tr.dataset.instr;
        tr.classList.toggle("sel", i === selInstr); tr.classList.toggle("dep", depInstr.has(i));
      }
      for (const el of document.querySelectorAll("#source .line.code")) {
        const ids = R.byLine.get(el.dataset.key) || [];
        el.classList.toggle("sel", ids.includes(selInstr));
        el.classList.toggle("dep", ids.some((i) => depInstr.has(i)));
      }
      if (!transient && shown >= 0) {
        for (const el of document.querySelectorAll("#regions tr.sel, #source .line.sel")) {
          if (el.closest("details").open) el.scrollIntoView({ block: "nearest" });
        }
      }
      if (!transient) {
        $("details").innerHTML = shown >= 0 ? issueHtml(R, shown, true) :
          `<p class="hint">Before the first instruction. Step forward, or click a box.</p>`;
      }
    }

    // -- source
    const gutter = new Map(); // static instruction -> whole-run row
    for (const row of d.regions[0].rows) gutter.set(row[0], row);
    $("source").innerHTML = d.files.map((f, fi) => {
      let lines = f.lines;
      if (!lines.length) { // an in-memory listing: the instructions' own lines
        lines = [];
        d.instrs.forEach((ins) => { if (ins[1] === fi) lines[ins[2] - 1] = ins[3]; });
      }
      const body = lines.map((text, n) => {
        const key = fi + ":" + (n + 1), ids = R.byLine.get(key);
        if (!ids) return `<span class="line"><span class="no">${n + 1}</span><span class="gut"></span>${esc(text || "")}</span>`;
        const row = gutter.get(ids[0]);
        let gut = "";
        if (row) {
          const count = (n) => n >= 10000 ? Math.round(n / 1000) + "k" : n;
          gut = row[2] && row[3] ? `U${count(row[2])}/V${count(row[3])}` : row[2] ? "U" : "V";
          if (row[1] > 1 && !(row[2] && row[3])) gut += "×" + count(row[1]);
          if (row[5]) gut += ` <span class="badge" title="stall clocks">${row[5]}</span>`;
        }
        return `<span class="line code" data-key="${key}"><span class="no">${n + 1}</span>` +
          `<span class="gut">${gut}</span>${esc(text || "")}</span>`;
      }).join("");
      return `<details class="file" open><summary>${esc(f.name)}</summary><pre>${body}</pre></details>`;
    }).join("");
    $("source").addEventListener("click", (ev) => {
      const el = ev.target.closest(".line.code");
      if (!el) return;
      const ids = R.byLine.get(el.dataset.key) || [];
      const k = ids.length ? R.lastStep.get(ids[0]) : undefined;
      if (k !== undefined) moveTo(k, null);
    });

    // -- region tables
    function totalsRows(reg) {
      return reg.rows.map((row) => {
        const [i, execs, u, v, , stall, partner, reasons] = row;
        const last = row[8];
        const it = R.iss[last];
        const pipe = execs > 1 ? (u && v ? `U${u} V${v}` : (u ? "U" : "V") + "×" + execs) : it[P];
        const why = Object.entries(reasons).map(([text, count]) =>
          esc(text) + (count > 1 ? ` (×${count})` : "")).join("<br>");
        return `<tr data-instr="${i}"><td class="mono">${esc(where(R, i))}</td><td class="mono">${esc(instrText(R, i))}</td>` +
          `<td class="mono pipe-${u ? "U" : "V"}">${pipe}</td><td class="num">${partner || ""}</td>` +
          `<td class="num">${it[CLOCK]}</td><td class="num">${stall || ""}</td><td class="why">${why}</td></tr>`;
      }).join("");
    }
    const MAX_ROWS = 3000;
    function executionRows(reg, ei) {
      const [a, b] = reg.executions[ei].span;
      const first = R.iss[a][CLOCK];
      const out = [];
      for (let k = a; k < b && k < a + MAX_ROWS; k++) {
        const it = R.iss[k], i = it[INSTR];
        const stall = it[STALLS].reduce((n, s) => n + s[1], 0);
        const why = it[STALLS].map((s) => `<span class="code" style="color:${color(R, s[0])}">${esc(s[0])}</span> ` +
          `${s[1]}: ${esc(d.strings[s[2]])}`).concat(it[ALONE] >= 0 ? ["alone: " + esc(d.strings[it[ALONE]])] : []);
        const partner = it[PARTNER] >= 0 ? d.instrs[R.iss[it[PARTNER]][INSTR]][2] : "";
        out.push(`<tr data-step="${k}"><td class="mono">${esc(where(R, i))}</td><td class="mono">${esc(instrText(R, i))}</td>` +
          `<td class="mono pipe-${it[P]}">${it[P]}</td><td class="num">${partner}</td>` +
          `<td class="num" title="clock ${it[CLOCK]} of the run">+${it[CLOCK] - first}</td><td class="num">${stall || ""}</td>` +
          `<td class="why">${why.join("<br>")}</td></tr>`);
      }
      if (b - a > MAX_ROWS) out.push(`<tr><td colspan="7" class="hint">${b - a - MAX_ROWS} more: step through the timeline</td></tr>`);
      return out.join("");
    }
    function regionMore(reg, s) {
      const stalls = Object.entries(s.stalls).map(([c, n]) =>
        `<span class="chip"><span class="swatch" style="background-color:${color(R, c)}"></span>${esc(c)} ${n}</span>`).join(" ");
      return `clocks issuing 2: ${s.slots[0]} · 1: ${s.slots[1]} · 0: ${s.slots[2]}` +
        (stalls ? ` · stall clocks: ${stalls}` : " · no stall clocks");
    }
    const HEAD = `<tr><th>source</th><th>instruction</th><th>pipe</th><th>with</th><th>issue</th>` +
      `<th>stall</th><th>reasons</th></tr>`;
    $("regions").innerHTML = d.regions.map((reg, ri) => {
      const n = reg.executions.length;
      const chooser = n > 1 ? `<div class="more">show <select data-region="${ri}">` +
        `<option value="-1">all ${n} executions (totals)</option><option value="0">first (#1)</option>` +
        `<option value="${n - 1}">warm (#${n}, the last)</option><option value="pick">iteration…</option></select> ` +
        `<input type="number" min="1" max="${n}" value="2" data-region="${ri}" hidden> of ${n}</div>` : "";
      return `<details class="region" open data-region="${ri}"><summary>${esc(reg.name)} ` +
        `<span class="nums">— ${summaryText(reg.total)}</span></summary>` +
        `<div class="more" id="more-${ri}">${regionMore(reg, reg.total)}</div>${chooser}` +
        `<table><thead>${HEAD}</thead><tbody id="rows-${ri}">${totalsRows(reg)}</tbody></table></details>`;
    }).join("");
    function pickExecution(ri, ei, fromTimeline) {
      const reg = d.regions[ri];
      picked[ri] = ei;
      const sel = document.querySelector(`#regions select[data-region="${ri}"]`);
      const num = document.querySelector(`#regions input[data-region="${ri}"]`);
      if (sel) {
        const n = reg.executions.length;
        const fixed = ei === -1 || ei === 0 || ei === n - 1;
        sel.value = fixed ? String(ei) : "pick";
        num.hidden = fixed; if (!fixed) num.value = ei + 1;
      }
      const s = ei >= 0 ? reg.executions[ei] : reg.total;
      $("rows-" + ri).innerHTML = ei >= 0 ? executionRows(reg, ei) : totalsRows(reg);
      $("more-" + ri).innerHTML = (ei >= 0 ? `execution ${ei + 1}: ${summaryText(s)}<br>` : "") + regionMore(reg, s);
      tl.state.picked = ei >= 0 ? [ri, ei] : null;
      if (ei >= 0) {
        tl.show(R.iss[reg.executions[ei].span[0]][CLOCK]);
        if (fromTimeline) document.querySelector(`details.region[data-region="${ri}"]`).open = true;
      }
      tl.render();
      highlight(tl.state.sel, false);
    }
    $("regions").addEventListener("change", (ev) => {
      const ri = +ev.target.dataset.region, n = d.regions[ri].executions.length;
      if (ev.target.tagName === "SELECT") {
        if (ev.target.value === "pick") {
          const num = ev.target.parentNode.querySelector("input");
          num.hidden = false; pickExecution(ri, Math.min(n, Math.max(1, +num.value)) - 1, false);
          ev.target.value = "pick"; num.hidden = false;
        } else pickExecution(ri, +ev.target.value, false);
      } else pickExecution(ri, Math.min(n, Math.max(1, +ev.target.value)) - 1, false);
    });
    $("regions").addEventListener("click", (ev) => {
      const tr = ev.target.closest("tr[data-step],tr[data-instr]");
      if (!tr) return;
      moveTo(tr.dataset.step !== undefined ? +tr.dataset.step : tr.dataset.instr !== undefined ?
        R.regionLast(+tr.dataset.instr, tr) : -1, null);
    });
    R.regionLast = (i, tr) => { // a totals row: its last execution inside that region
      const reg = d.regions[+tr.closest("details.region").dataset.region];
      const row = reg.rows.find((r) => r[0] === i);
      return row ? row[8] : R.lastStep.get(i);
    };
    for (const el of [$("regions"), $("source")]) {
      el.addEventListener("mouseover", (ev) => { // a row: why, in the side panel
        const tr = ev.target.closest("tr[data-step],tr[data-instr]");
        if (!tr) return;
        const k = tr.dataset.step !== undefined ? +tr.dataset.step : R.regionLast(+tr.dataset.instr, tr);
        if (k === undefined || k < 0) return;
        highlight(k, true);
        $("details").innerHTML = issueHtml(R, k, true);
      });
      el.addEventListener("mouseleave", () => highlight(tl.state.sel, false));
    }
    document.addEventListener("click", (ev) => {
      const a = ev.target.closest("a.jump");
      if (a) { ev.preventDefault(); moveTo(+a.dataset.goto, null); }
    });

    // -- step mode
    const S = d.states;
    const checkpoints = S ? [S.start] : [];
    const EVERY = 256;
    function stateAt(k) { // registers after step k (-1: at the start)
      if (!S) return null;
      k = Math.max(-1, Math.min(k, S.changes.length - 1));
      const c = Math.floor((k + 1) / EVERY);
      while (checkpoints.length <= c) {
        const i = checkpoints.length;
        const s = Object.assign({}, checkpoints[i - 1]);
        for (let j = (i - 1) * EVERY; j < i * EVERY; j++) Object.assign(s, S.changes[j]);
        checkpoints.push(s);
      }
      const s = Object.assign({}, checkpoints[c]);
      for (let j = c * EVERY; j <= k; j++) Object.assign(s, S.changes[j]);
      return s;
    }
    function lastAtClock(c) { return lowerBound(R.n, (k) => R.iss[k][CLOCK] > c) - 1; }
    function moveTo(k, clock) {
      // k: the last instruction that has issued; clock: the clock shown (null: k's own)
      k = Math.max(-1, Math.min(R.n - 1, k));
      const prev = cursor.k;
      if (clock === null) clock = k >= 0 ? R.iss[k][CLOCK] : -1;
      // changed: what the instructions since the previous position wrote (stepping
      // forward a little), or what this instruction wrote (stepping back, jumping)
      const lo = k > prev && k - prev <= 64 ? prev : k - 1;
      cursor.changed = new Set();
      for (let j = Math.max(0, lo + 1); S && j <= k && j < S.changes.length; j++) {
        for (const name of Object.keys(S.changes[j])) cursor.changed.add(name);
      }
      cursor.prev = lo;
      cursor.k = k; cursor.clock = clock;
      tl.state.cursor = clock;
      tl.show(Math.max(0, clock));
      tl.render();
      highlight(k, false);
      position();
      registers();
    }
    function position() {
      const c = cursor.clock, k = cursor.k;
      let text = `step ${k + 1}/${R.n} · clock ${c < 0 ? "–" : c}/${R.end}`;
      if (c >= 0) {
        const here = [];
        const a = lowerBound(R.n, (j) => R.iss[j][CLOCK] >= c);
        for (let j = a; j < R.n && R.iss[j][CLOCK] === c; j++) here.push(`${R.iss[j][P]}: ${instrText(R, R.iss[j][INSTR])}`);
        if (here.length) text += " · " + here.join(" | ");
        else {
          const b = R.blocks.find((x) => x.from <= c && c < x.to);
          if (b) text += ` · stall (${R.iss[b.k][STALLS][b.si][0]}) before ${instrText(R, R.iss[b.k][INSTR])}`;
          else if (k >= 0 && c < R.iss[k][CLOCK] + R.iss[k][DUR]) text += ` · busy: ${instrText(R, R.iss[k][INSTR])}`;
          else text += " · nothing issues";
        }
      } else text += " · before the first instruction";
      $("position").textContent = text;
    }
    let laneFormat = "w", numberFormat = "hex";
    $("reg-format").innerHTML = `MMX as <select id="mm-lanes"><option value="b">bytes</option>` +
      `<option value="w" selected>words</option><option value="d">dwords</option><option value="q">qword</option></select> ` +
      `<select id="mm-numbers"><option value="hex">hex</option><option value="u">unsigned</option>` +
      `<option value="s">signed</option></select>`;
    $("mm-lanes").onchange = (ev) => { laneFormat = ev.target.value; registers(); };
    $("mm-numbers").onchange = (ev) => { numberFormat = ev.target.value; registers(); };
    function lanes(hex) {
      const digits = { b: 2, w: 4, d: 8, q: 16 }[laneFormat];
      const out = [];
      for (let i = 0; i < 16; i += digits) out.push(hex.slice(i, i + digits));
      return out; // most significant lane first, as Intel draws them
    }
    function laneText(h) {
      if (numberFormat === "hex") return h;
      const v = BigInt("0x" + h), bits = BigInt(h.length * 4);
      const signed = numberFormat === "s" && v >> (bits - 1n) ? v - (1n << bits) : v;
      return signed.toString().padStart(Math.ceil(h.length * 1.25), " ");
    }
    const FLAGS = [["CF", 0], ["PF", 2], ["AF", 4], ["ZF", 6], ["SF", 7], ["DF", 10], ["OF", 11]];
    function registers() {
      const box = $("registers");
      if (!S) { box.innerHTML = `<p class="hint">No register record in this report.</p>`; return; }
      if (cursor.k >= S.changes.length) {
        box.innerHTML = `<p class="hint">Registers were recorded for the first ${S.changes.length} of ${S.executed} instructions.</p>`;
        return;
      }
      const s = stateAt(cursor.k), before = stateAt(cursor.prev);
      const ch = (n) => cursor.changed.has(n) ? " changed" : "";
      const gprs = ["eax", "ebx", "ecx", "edx", "esi", "edi", "ebp", "esp"].map((n) =>
        `<span class="r" data-reg="${n}"><span class="n">${n}</span><span class="v${ch(n)}">${s[n]}</span></span>`).join("");
      const fl = parseInt(s.eflags, 16);
      const set = FLAGS.filter(([, b]) => fl >> b & 1).map(([f]) => f).join(" ");
      const mm = [];
      for (let i = 0; i < 8; i++) {
        const n = "mm" + i, now = lanes(s[n]), old = lanes(before[n]);
        const cells = now.map((h, j) => `<span class="${h !== old[j] && ch(n) ? "lane-changed" : ""}">${laneText(h)}</span>`).join(" ");
        mm.push(`<div class="r" data-reg="${n}"><span class="n">${n}</span><span class="v${ch(n)}" data-value="${s[n]}">${cells}</span></div>`);
      }
      const sw = parseInt(s.fpu_sw, 16), tags = parseInt(s.fpu_tags, 16), top = (sw >> 11) & 7;
      const st = [];
      for (let j = 0; j < 8; j++) {
        const n = "st" + j, phys = (top + j) & 7, empty = ((tags >> (2 * phys)) & 3) === 3;
        const [hex, value] = s[n].split(" ");
        st.push(`<div class="r" data-reg="${n}"><span class="n">st(${j})</span>` + (empty ?
          `<span class="empty${ch(n) || ch("fpu_tags")}">empty</span>` :
          `<span class="v${ch(n)}">${hex.startsWith("ffff") ? "NaN: MMX data" : esc(value)}</span> ` +
          `<span class="hint">${hex}</span>`) + `</div>`);
      }
      box.innerHTML = `<div class="section">general registers</div><div class="grid">${gprs}</div>` +
        `<div class="r" data-reg="eflags"><span class="n">eflags</span><span class="v${ch("eflags")}">${s.eflags} [${set}]</span></div>` +
        `<div class="section">MMX (lanes high to low)</div>${mm.join("")}` +
        `<div class="section">x87 stack · TOP ${top} · CW <span class="${ch("fpu_cw").trim()}">${s.fpu_cw}</span> · ` +
        `SW <span class="${ch("fpu_sw").trim()}">${s.fpu_sw}</span></div>${st.join("")}`;
    }
    $("step-start").onclick = () => moveTo(-1, -1);
    $("step-end").onclick = () => moveTo(R.n - 1, null);
    $("step-fwd").onclick = () => moveTo(cursor.k + 1, null);
    $("step-back").onclick = () => moveTo(cursor.k - 1, null);
    $("step-fwd-clock").onclick = () => {
      const c = Math.min(R.end, cursor.clock + 1); moveTo(lastAtClock(c), c);
    };
    $("step-back-clock").onclick = () => {
      const c = Math.max(-1, cursor.clock - 1); moveTo(c < 0 ? -1 : lastAtClock(c), c);
    };
    document.addEventListener("keydown", (ev) => {
      if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
      const keys = { ArrowRight: ev.shiftKey ? "step-fwd-clock" : "step-fwd",
        ArrowLeft: ev.shiftKey ? "step-back-clock" : "step-back", Home: "step-start", End: "step-end" };
      if (keys[ev.key]) { ev.preventDefault(); $(keys[ev.key]).click(); }
    });
    tl.render();
    moveTo(-1, -1);
  }

  // ---- the diff page: two timelines on one clock axis ----------------------------------
  function diffPage() {
    const A = prepare(DATA.a), B = prepare(DATA.b);
    const marks = (steps, cls) => new Map(steps.map((k) => [k, cls]));
    $("title").textContent = DATA.a.title + "  vs  " + DATA.b.title;
    $("config").innerHTML = "A: " + configText(DATA.a) + "<br>B: " + configText(DATA.b);
    const ta = DATA.a.regions[0].total, tb = DATA.b.regions[0].total;
    $("totals").innerHTML = `A: ${summaryText(ta)}<br>B: ${summaryText(tb)} · ` +
      `<b>${tb.clocks - ta.clocks >= 0 ? "+" : ""}${tb.clocks - ta.clocks}</b> clocks · pairs gained ` +
      `<b>${DATA.pairs.gained.length}</b>, lost <b>${DATA.pairs.lost.length}</b>`;
    $("legend").innerHTML = legend(B) + `<span class="chip"><span class="swatch gained"></span>pair gained (B)</span>` +
      `<span class="chip"><span class="swatch lost"></span>pair lost (A)</span>`;
    const tracks = [{ R: A, prefix: "A ", marks: marks(DATA.pairs.lost, "lost") },
                    { R: B, prefix: "B ", marks: marks(DATA.pairs.gained, "gained") }];
    const tl = Timeline(tracks, {
      hover(t, k, si, ev) { showTip(si >= 0 ? stallHtml(t.R, k, si, false) : issueHtml(t.R, k, false), ev); },
      hoverBand() {}, leave: hideTip, click(t, k) { tl.show(t.R.iss[k][CLOCK]); }, pickExecution() {},
    });
    function pairList(R, steps, what) {
      return `<h2>Pairs ${what} (${steps.length})</h2><table><thead><tr><th>clock</th><th>U</th><th>V</th></tr></thead><tbody>` +
        steps.map((k) => `<tr><td class="num">${R.iss[k][CLOCK]}</td><td class="mono">${esc(instrText(R, R.iss[k][INSTR]))}</td>` +
          `<td class="mono">${esc(instrText(R, R.iss[k + 1][INSTR]))}</td></tr>`).join("") + `</tbody></table>`;
    }
    document.querySelector("#table-pane h2").textContent = "Pairs, B against A";
    $("regions").innerHTML = pairList(B, DATA.pairs.gained, "gained in B");
    $("source-pane").style.display = "none";
    $("side").style.display = "block";
    $("side").innerHTML = pairList(A, DATA.pairs.lost, "lost from A");
    tl.render();
  }

  if (MODE === "diff") diffPage(); else reportPage();
})();
