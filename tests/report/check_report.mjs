// Opens an anpc report.html in headless Chromium (Debian's /usr/bin/chromium, or $CHROMIUM) and
// checks it: no console errors and no network, every figure present and non-empty, each
// animation's robot moves with its time slider and with play, each table named in TABLE_IDS
// (comma-separated) has rows; a report without tables to check must have animations. Saves a
// screenshot.
//   node check_report.mjs REPORT_HTML SCREENSHOT_PNG [TABLE_IDS]
// Prints one line per check; exits 1 on the first failed batch of checks.
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";

const [reportPath, screenshotPath, tableList] = process.argv.slice(2);
const tables = (tableList || "").split(",").filter((t) => t.length > 0);
if (!reportPath || !screenshotPath) {
  console.error("usage: node check_report.mjs REPORT_HTML SCREENSHOT_PNG");
  process.exit(2);
}

const failures = [];
function check(ok, what) {
  console.log((ok ? "ok   " : "FAIL ") + what);
  if (!ok) failures.push(what);
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "anpc-chromium-"));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
  viewport: { width: 1200, height: 900 },
});
try {
  const page = context.pages()[0] ?? (await context.newPage());
  const errors = [];
  const outside = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => {
    const url = r.url();
    if (!url.startsWith("file:") && !url.startsWith("data:")) outside.push(url);
  });
  await page.goto(pathToFileURL(path.resolve(reportPath)).href, { waitUntil: "load" });

  const data = JSON.parse(await page.locator("#report-data").textContent());
  check(data.figures.length > 0, `the report lists ${data.figures.length} figures`);
  for (const name of data.figures) {
    const img = page.locator(`#fig-${name} img`);
    const count = await img.count();
    if (count !== 1) { check(false, `figure ${name} present`); continue; }
    const { width, height, src } = await img.evaluate((e) => ({
      width: e.naturalWidth, height: e.naturalHeight, src: e.getAttribute("src") }));
    const prefix = "data:image/svg+xml;base64,";
    const svg = src.startsWith(prefix) ? Buffer.from(src.slice(prefix.length), "base64").toString() : "";
    // gnuplot draws each curve as a <path>; a figure with none has no data in it.
    const paths = (svg.match(/<path /g) || []).length;
    check(width > 0 && height > 0 && paths > 0,
          `figure ${name}: ${width}x${height} px, ${paths} paths`);
  }

  for (const id of tables) {
    const rows = await page.locator(`table#${id} tr`).count();
    check(rows > 1, `table ${id}: ${rows - 1} rows`);
  }
  if (tables.length === 0) {
    check(data.animations.length > 0, `the report has ${data.animations.length} animations`);
  }
  for (const a of data.animations) {
    const robot = page.locator(`#robot-${a.id}`);
    const slider = page.locator(`#slider-${a.id}`);
    const before = await robot.getAttribute("transform");
    const max = Number(await slider.getAttribute("max"));
    await slider.evaluate((e, v) => {
      e.value = String(v);
      e.dispatchEvent(new Event("input", { bubbles: true }));
    }, max / 2);
    const after = await robot.getAttribute("transform");
    check(before !== after && /translate\(.+\) rotate\(.+\)/.test(after),
          `${a.id}: the slider moves the robot (${before} -> ${after})`);
    const marks = await robot.locator("line").evaluateAll((ls) => ls.map((l) => l.getAttribute("x1")));
    check(marks.length === 6, `${a.id}: two wheels with three marks each`);
    // Play from the start for a moment: the slider and the robot move on by themselves.
    await slider.evaluate((e) => { e.value = e.min; e.dispatchEvent(new Event("input")); });
    const start = await robot.getAttribute("transform");
    await page.locator(`#play-${a.id}`).click();
    await page.waitForTimeout(400);
    await page.locator(`#play-${a.id}`).click();
    const played = Number(await slider.inputValue());
    check(played > 0 && (await robot.getAttribute("transform")) !== start,
          `${a.id}: play advances the time (to ${played.toFixed(2)} s) and the robot`);
  }
  // The first animation half-way, for the pictures: the top of the page, and that animation.
  if (data.animations.length > 0) {
    const first = data.animations[0].id;
    await page.locator(`#slider-${first}`).evaluate((e) => {
      e.value = String(Number(e.max) / 2);
      e.dispatchEvent(new Event("input"));
    });
    fs.mkdirSync(path.dirname(path.resolve(screenshotPath)), { recursive: true });
    await page.locator(`#anim-${first}`).locator("xpath=..").screenshot({
      path: screenshotPath.replace(/\.png$/, "") + "-animation.png" });
  }
  check(errors.length === 0, `no console errors${errors.length ? ": " + errors.join(" | ") : ""}`);
  check(outside.length === 0, `no network requests${outside.length ? ": " + outside.join(" ") : ""}`);
  fs.mkdirSync(path.dirname(path.resolve(screenshotPath)), { recursive: true });
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.screenshot({ path: screenshotPath, fullPage: false });
  console.log(`screenshot: ${screenshotPath}`);
} finally {
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
process.exit(failures.length === 0 ? 0 : 1);
