// Opens MCAP files in Foxglove Studio (the @foxglove/studio-base 1.48.0 bundle) in headless
// Chromium, each with a layout, and reports what the viewer shows, read from the page:
// the page's errors, the Problems list, the topic list with its message counts, and per panel
// of the layout what it draws (coloured pixels of its screenshot, or its text). The Rust test
// crates/trim-cli/tests/it/viewer.rs runs this and judges the report against the file.
//
//   node check.mjs JOB.json
//
// JOB.json: { "vendor": DIR (from scripts/install-viewer.sh), "chromium": PATH,
//             "layouts": DIR, "screenshots": DIR,
//             "cases": [{ "name", "file", "layout", "time": RFC 3339 or null }] }
// Prints one JSON report: { "cases": [{ "name", "page_errors", "problems", "topics":
//   [{ "topic", "schema", "count" }], "panels": [{ "id", "saturated_px", "airframe_px",
//   "text" }], "screenshot", "seconds" }] }.
import { readFileSync, mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import puppeteer from "puppeteer-core";

import { decodePng, hsv } from "./png.mjs";
import { serve } from "./serve.mjs";

const here = new URL(".", import.meta.url).pathname;
const job = JSON.parse(readFileSync(process.argv[2], "utf8"));
const VIEWPORT = { width: 1600, height: 1000 };
// How long a file may take to load and draw before the check reads what is there.
const LOAD_TIMEOUT_MS = 90_000;
// How long the check plays the file before reading the panels.
const PLAY_MS = 1500;
// The airframe colour of `viz::AIRFRAME_RGB` (purple, hue 293°), shaded: hue 270–320°, saturated.
// No other part of the scene has it (the helices are blue and orange, the velocity and body
// axes red, green and blue, the grid blue, the viewer's frame connectors yellow).
const isAirframe = ([h, s, v]) => h >= 270 && h <= 320 && s > 0.4 && v > 0.25;
// Data drawn in a colour: saturated, not near black or white (panel chrome is grey).
const isSaturated = ([, s, v]) => s > 0.35 && v > 0.15;

const files = new Map();
const server = await serve((p) => {
  if (p.startsWith("/page/")) return join(here, "page", p.slice("/page/".length));
  if (p.startsWith("/vendor/")) return join(job.vendor, p.slice("/vendor/".length));
  if (p.startsWith("/layouts/")) return join(job.layouts, p.slice("/layouts/".length));
  if (p === "/report.html") return job.report;
  return files.get(p);
});
const browser = await puppeteer.launch({
  executablePath: job.chromium,
  headless: true,
  // Puppeteer adds --disable-background-networking, --disable-component-update and
  // --disable-sync itself; on a closed network Chromium's own connections are refused, so
  // QUIC is off too.
  args: [
    "--no-sandbox",
    "--disable-quic",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    `--window-size=${VIEWPORT.width},${VIEWPORT.height}`,
  ],
});
mkdirSync(job.screenshots, { recursive: true });

const report = { cases: [] };
try {
  for (const c of job.cases) {
    report.cases.push(await check(c));
  }
  if (job.report) report.report = await checkReport(job.report);
} finally {
  await browser.close();
  await server.close();
}
process.stdout.write(JSON.stringify(report, null, 1) + "\n");

async function check(c) {
  const started = Date.now();
  const urlPath = `/files/${c.name}.mcap`;
  files.set(urlPath, c.file);
  const layout = JSON.parse(readFileSync(join(job.layouts, `${c.layout}.json`), "utf8"));
  const page = await browser.newPage();
  await page.setViewport(VIEWPORT);
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e?.stack ?? e)));
  page.on("console", (m) => {
    // The app logs its player problems to the console too; those are read from the
    // Problems list below. A resource the page asks for and the server lacks (the bundle
    // probes for optional fonts and source maps) is not an error of the file.
    const text = m.text();
    if (m.type() === "error" && !text.startsWith("Player problem") && !text.startsWith("Failed to load resource")) {
      pageErrors.push(`console: ${text}`);
    }
  });
  const params = new URLSearchParams({
    ds: "remote-file",
    "ds.url": `${server.url}${urlPath}`,
    layoutId: c.layout,
  });
  if (c.time) params.set("time", c.time);
  await page.goto(`${server.url}/page/index.html?${params}`);

  // Loaded: every topic has its count and the counts stay put for two seconds.
  const topics = await waitForTopics(page);
  await dismissHints(page);
  // Play for a moment, as a user would: the log panel shows the entries it receives while
  // playing (a seek alone fills none), and the 3D view follows the trims.
  await page.click('button[title="Play"]').catch(() => {});
  await sleep(PLAY_MS);
  await page.click('button[title="Pause"]').catch(() => {});
  // Give the panels time to draw what they read (plots load the whole file in blocks).
  const screenshot = join(job.screenshots, `${c.name}.png`);
  const panels = await waitForPanels(page, layout, screenshot);
  const problems = await readProblems(page);
  await page.close();
  return {
    name: c.name,
    page_errors: pageErrors,
    problems,
    topics,
    panels,
    screenshot,
    seconds: (Date.now() - started) / 1000,
  };
}

async function readTopics(page) {
  return page.$$eval('[data-topic-stat="count"]', (els) =>
    els.map((e) => {
      const item = e.closest("li");
      const secondary = item?.querySelector(".MuiListItemText-secondary");
      return { topic: e.dataset.topic, schema: secondary?.textContent ?? null, count: e.textContent };
    }),
  );
}

async function waitForTopics(page) {
  const deadline = Date.now() + LOAD_TIMEOUT_MS;
  let last = "";
  let stableSince = Date.now();
  for (;;) {
    const topics = await readTopics(page);
    const now = JSON.stringify(topics);
    const complete = topics.length > 0 && topics.every((t) => /^[\d,]+$/.test(t.count));
    if (now !== last) {
      last = now;
      stableSince = Date.now();
    } else if (complete && Date.now() - stableSince > 2000) {
      return topics.map((t) => ({ ...t, count: Number(t.count.replace(/,/g, "")) }));
    }
    if (Date.now() > deadline) {
      return topics.map((t) => ({ ...t, count: Number(String(t.count).replace(/,/g, "")) }));
    }
    await sleep(250);
  }
}

// The 3D panel's first-use hint ("Open settings to configure topics and layers") covers a
// corner of the panel: closed as a user would.
async function dismissHints(page) {
  const closers = await page.$$('[aria-label="Dismiss"]');
  for (const b of closers) {
    await b.click().catch(() => {});
  }
}

// The panels' boxes on the page (their toolbars, 30 px, left out: what a panel draws, not its
// title or icons) and their text.
async function panelBoxes(page, ids) {
  const out = [];
  for (const id of ids) {
    const handle = await page.$(`[data-testid="panel-mouseenter-container ${id}"]`);
    if (!handle) {
      out.push({ id, found: false, box: undefined, text: "" });
      continue;
    }
    const box = await handle.boundingBox();
    const text = await handle.evaluate((el) => el.innerText);
    out.push({ id, found: true, box: { x: box.x, y: box.y + 30, width: box.width, height: box.height - 30 }, text });
  }
  return out;
}

// Counts coloured and airframe pixels of each panel's box in one screenshot of the page.
function measure(png, boxes) {
  return boxes.map(({ id, found, box, text }) => {
    let saturated = 0;
    let airframe = 0;
    if (box) {
      const [x0, y0] = [Math.max(0, Math.round(box.x)), Math.max(0, Math.round(box.y))];
      const x1 = Math.min(png.width, Math.round(box.x + box.width));
      const y1 = Math.min(png.height, Math.round(box.y + box.height));
      for (let y = y0; y < y1; y++) {
        for (let x = x0; x < x1; x++) {
          const i = (y * png.width + x) * 4;
          const p = hsv(png.rgba[i], png.rgba[i + 1], png.rgba[i + 2]);
          saturated += isSaturated(p);
          airframe += isAirframe(p);
        }
      }
    }
    return { id, found, saturated_px: saturated, airframe_px: airframe, text };
  });
}

// Screenshots the page until every panel of the layout draws something, or the time is up.
// Plots are drawn by a worker onto a canvas that the page swaps in as data blocks arrive, so
// one screenshot may catch a panel between two frames: each panel keeps the most it drew in
// any of them, and the screenshot kept is the one where the most panels drew.
async function waitForPanels(page, layout, screenshot) {
  const ids = Object.keys(layout.configById);
  const deadline = Date.now() + LOAD_TIMEOUT_MS;
  let best = ids.map((id) => ({ id, found: false, saturated_px: 0, airframe_px: 0, text: "" }));
  let bestShot = { drawn: -1 };
  for (let round = 0; ; round++) {
    await sleep(1000);
    const boxes = await panelBoxes(page, ids);
    const shot = await page.screenshot({ type: "png" });
    const now = measure(decodePng(shot), boxes);
    if (process.env.TRIM_MCAP_VIEWER_DEBUG) {
      console.error(JSON.stringify(now.map((p) => [p.id, p.saturated_px, p.airframe_px, p.text.length])));
    }
    best = best.map((b, i) => ({
      id: b.id,
      found: b.found || now[i].found,
      saturated_px: Math.max(b.saturated_px, now[i].saturated_px),
      airframe_px: Math.max(b.airframe_px, now[i].airframe_px),
      text: now[i].text.length >= b.text.length ? now[i].text : b.text,
    }));
    const drawn = now.filter((p) => p.saturated_px > 0 || p.text.length > 40).length;
    if (drawn > bestShot.drawn) bestShot = { drawn, shot };
    const all = best.every((p) => p.saturated_px > 0 || p.text.length > 40);
    if ((all && round >= 2) || Date.now() > deadline) {
      writeFileSync(screenshot, bestShot.shot);
      return best;
    }
  }
}

async function readProblems(page) {
  const tabs = await page.$$('[role="tab"]');
  for (const t of tabs) {
    const label = await t.evaluate((el) => el.textContent ?? "");
    if (label.startsWith("Problems")) {
      await t.click();
      await sleep(500);
      break;
    }
  }
  return page.evaluate(() => {
    const text = document.body.innerText;
    if (text.includes("No problems found")) return [];
    // The Problems list: one button per problem, its message as text.
    const items = [...document.querySelectorAll('[role="tabpanel"] li, .MuiList-root li')];
    const found = items.map((li) => li.innerText.trim()).filter((t) => t.length > 0);
    return found.length > 0 ? found : ["(Problems tab without 'No problems found' and no list)"];
  });
}

// The report page of `analyze --out`: opened as a person would open it, its sections and
// inline plots read from the page, a full-page screenshot kept.
async function checkReport(file) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1200, height: 900 });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e?.stack ?? e)));
  page.on("console", (m) => {
    if (m.type() === "error") errors.push(`console: ${m.text()}`);
  });
  page.on("requestfailed", (r) => errors.push(`request failed: ${r.url()}`));
  await page.goto(`${server.url}/report.html`, { waitUntil: "load" });
  const seen = await page.evaluate(() => ({
    sections: [...document.querySelectorAll("section[id]")].map((s) => ({
      id: s.id,
      heading: s.querySelector("h2")?.textContent ?? "",
      rows: s.querySelectorAll("tr").length,
      text_chars: s.innerText.length,
    })),
    svgs: [...document.querySelectorAll("section#plots svg")].filter(
      (svg) => svg.getBoundingClientRect().width > 100 && svg.querySelectorAll("circle, path, polyline, rect").length > 3,
    ).length,
    title: document.title,
  }));
  const screenshot = join(job.screenshots, "report.png");
  await page.screenshot({ path: screenshot, fullPage: true });
  await page.close();
  return { page_errors: errors, ...seen, screenshot };
}

function sleep(ms) {
  return new Promise((ok) => setTimeout(ok, ms));
}
