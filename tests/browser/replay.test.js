// Opens a run's replay.html in headless Chromium, as a person would, and checks what is drawn.
//
//   node replay.test.js DIR      (DIR holds replay.html and report.json, e.g. a demo's --out)
//
// Fails (exit 1) on any page error or console error, on a blank canvas, or when, at the last
// step, some robot that report.json says reached its goal is not drawn there in its mode's colour.
"use strict";

const fs = require("fs");
const os = require("os");
const path = require("path");
const { pathToFileURL } = require("url");
const { chromium } = require("playwright-core");

const dir = path.resolve(process.argv[2] || "catswarm-out");
const html = path.join(dir, "replay.html");
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";
const failures = [];
let passed = 0;
const fail = (msg) => {
  failures.push(msg);
  console.error("FAIL " + msg);
};
const pass = (msg) => {
  passed++;
  console.log("ok   " + msg);
};

function close(a, b, tol) {
  return a.length >= 3 && [0, 1, 2].every((k) => Math.abs(a[k] - b[k]) <= tol);
}

async function main() {
  if (!fs.existsSync(html)) throw new Error(`${html} does not exist; run catswarm demo --out ${dir} first`);
  const report = JSON.parse(fs.readFileSync(path.join(dir, "report.json"), "utf8"));
  const text = fs.readFileSync(html, "utf8");
  const outside = [/https?:\/\//i, /<link/i, /\bsrc\s*=/i, /cdn\./i, /jsdelivr|unpkg|googleapis/i];
  const found = outside.filter((re) => re.test(text));
  if (found.length) fail(`replay.html refers outside itself: ${found.join(" ")}`);
  else pass("replay.html is self-contained (no URL, <link>, src= or CDN)");

  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "catswarm-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath,
    headless: true,
    args: [
      "--headless",
      "--no-sandbox",
      "--disable-gpu",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
      "--no-first-run",
    ],
    viewport: { width: 1280, height: 900 },
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    page.on("pageerror", (e) => fail(`page error: ${e.message}`));
    page.on("console", (m) => {
      if (m.type() === "error") fail(`console error: ${m.text()}`);
    });
    // Nothing may come from the network.
    page.on("request", (r) => {
      if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) fail(`network request: ${r.url()}`);
    });
    await page.goto(pathToFileURL(html).href);
    await page.waitForFunction(() => window.catswarmReplay && window.catswarmReplay.ready, null, { timeout: 20000 });
    const info = await page.evaluate(() => ({ steps: catswarmReplay.steps, robots: catswarmReplay.robots }));
    if (info.steps !== report.summary.steps) fail(`the page has ${info.steps} steps, report.json ${report.summary.steps}`);
    if (info.robots !== report.robots.length) fail(`the page has ${info.robots} robots, report.json ${report.robots.length}`);

    // The canvas shows something besides the background.
    const drawn = await page.evaluate(() => {
      const c = document.getElementById("view");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      const bg = catswarmReplay.background;
      let n = 0;
      for (let k = 0; k < d.length; k += 4) {
        if (Math.abs(d[k] - bg[0]) + Math.abs(d[k + 1] - bg[1]) + Math.abs(d[k + 2] - bg[2]) > 30) n++;
      }
      return { n, total: d.length / 4 };
    });
    if (drawn.n < drawn.total * 0.02) fail(`only ${drawn.n} of ${drawn.total} canvas pixels differ from the background`);
    else pass(`canvas: ${drawn.n} of ${drawn.total} pixels drawn`);

    // Play for a moment, then move the slider to the last step as a person would.
    await page.click("#play");
    await page.waitForTimeout(400);
    const box = await page.locator("#step").boundingBox();
    await page.mouse.click(box.x + box.width - 1, box.y + box.height / 2);
    await page.locator("#step").press("End");
    const at = await page.evaluate(() => catswarmReplay.step());
    if (at !== info.steps) fail(`the slider's end shows step ${at}, not the last step ${info.steps}`);
    else pass(`slider at the last step (${at})`);

    const goalsChecked = await page.evaluate(() => {
      const R = catswarmReplay;
      const last = R.positions(R.steps);
      return R.goals().map((g, i) => {
        const s = R.toScreen(g[0], g[1]);
        return {
          name: R.names[i],
          dist: Math.hypot(last[i][0] - g[0], last[i][1] - g[1]),
          pixel: R.pixel(s[0], s[1]),
          robotPixel: R.robotPixel(i),
          color: R.modeColor(i),
          mode: R.mode(i),
        };
      });
    });
    let atGoal = 0;
    goalsChecked.forEach((g, i) => {
      if (!report.robots[i].reached) return;
      // Positions are packed to 1/64 of a cell.
      if (g.dist > 0.02) fail(`${g.name}: at the last step it is ${g.dist.toFixed(3)} from its goal`);
      if (!close(g.pixel, g.color, 24)) fail(`${g.name}: the pixel at its goal is ${g.pixel}, not its colour ${g.color}`);
      else atGoal++;
    });
    const reached = report.robots.filter((r) => r.reached).length;
    if (atGoal === reached) pass(`${atGoal}/${reached} robots that reached their goals are drawn there`);

    // The toggles redraw without a page error, and the canvas can still be read afterwards (the
    // corner pixel before them is printed; what they draw is not compared).
    const before = await page.evaluate(() => catswarmReplay.pixel(10, 10).join(","));
    for (const id of ["#field", "#paths", "#trails", "#labels"]) await page.click(id);
    const after = await page.evaluate(() => {
      const c = document.getElementById("view");
      return c.toDataURL().length;
    });
    if (!(after > 0)) fail("the canvas cannot be read after the toggles");
    else pass(`toggles redraw (corner pixel ${before})`);
    if (process.env.SCREENSHOT) await page.screenshot({ path: process.env.SCREENSHOT });
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
}

main()
  .then(() => {
    console.log(`${passed} passed, ${failures.length} failed`);
    if (failures.length) process.exit(1);
  })
  .catch((e) => {
    console.error("FAIL " + (e && e.stack ? e.stack : e));
    console.log(`${passed} passed, ${failures.length + 1} failed`);
    process.exit(1);
  });
