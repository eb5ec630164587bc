// The live viewer's cost to the run (docs/viewer.md; issue target: under 5 % with a browser
// connected, nothing without one): the default run (60 s simulated) alternated without --view,
// with --view and no browser, with --view and a headless Chromium page opened for the run, and
// with --view and a page left open from run to run (it reconnects to each), N times; prints each
// realtime_factor and the medians' ratios. A whole-process measurement (the browser
// is another process), so it is a script beside the Google Benchmark programs, not one of them.
// Usage: node bench/view_overhead.mjs build/bin/efish [N=5] [DURATION_S: the scenario's 60 s]
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const require = createRequire(path.join(root, 'apps/efish/viewer/package.json'));
const { chromium } = require('playwright-core');
const [efish, nArg, durationArg] = process.argv.slice(2);
const n = Number(nArg || 5);
const out = fs.mkdtempSync(path.join(os.tmpdir(), 'efish-view-bench-'));
const scenario = path.join(root, 'scenarios/default.yaml');

function run(args, onUrl) {
  return new Promise((resolve, reject) => {
    const p = spawn(efish, args, { stdio: ['ignore', 'pipe', 'ignore'] });
    let text = '';
    p.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/efish view: (http:\S+)/);
      if (m && onUrl && !p.seen) { p.seen = true; onUrl(m[1]); }
    });
    p.on('exit', (code) => (code === 0 ? resolve() : reject(new Error(`efish exited ${code}`))));
  });
}

const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-background-networking'] });
const rtf = { plain: [], view: [], browser: [], tab: [] };
const port = 8799;  // the tab's port: the same for every run, as a viewer tab left open uses
let tab = null;     // opened at the first 'tab' run (a warm-up, not counted), then left open
for (let i = 0; i <= n; i++) {
  for (const mode of ['plain', 'view', 'browser', 'tab']) {
    if (i === 0 && mode !== 'tab') continue;
    const dir = path.join(out, mode);
    const args = ['run', scenario, '--no-plot', '--out', dir];
    if (durationArg) args.push('--set', `simulation.duration_s=${durationArg}`);
    if (mode === 'view' || mode === 'browser') args.push('--view', '--port', '0');
    if (mode === 'tab') args.push('--view', '--port', String(port));
    // 'browser': a page (its renderer process made before the run) loads the address once the
    // run prints it. 'tab': the page stays open from run to run and reconnects by itself.
    const page = mode === 'browser' ? await browser.newPage() : null;
    if (mode === 'tab' && !tab) tab = await browser.newPage();
    await run(args, page ? (url) => page.goto(url) : mode === 'tab' && i === 0 ? (url) => tab.goto(url) : null);
    if (page) await page.close();
    if (i === 0) continue;
    const s = JSON.parse(fs.readFileSync(path.join(dir, 'summary.json'), 'utf8'));
    rtf[mode].push(s.realtime_factor);
    console.log(`${i}/${n} ${mode.padEnd(8)} realtime_factor ${s.realtime_factor.toFixed(2)}`);
  }
}
const runs = tab ? await tab.evaluate(() => window.efishView.runs) : 0;
console.log(`the tab left open drew ${runs} runs`);
await browser.close();
const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
const m = Object.fromEntries(Object.entries(rtf).map(([k, v]) => [k, median(v)]));
const slower = (x) => `${(100 * (1 - x / m.plain)).toFixed(1)} % slower`;
console.log(`medians: without --view ${m.plain.toFixed(2)}x, --view alone ${m.view.toFixed(2)}x ` +
  `(${slower(m.view)}), --view + a page opened for the run ${m.browser.toFixed(2)}x (${slower(m.browser)}), ` +
  `--view + a page left open ${m.tab.toFixed(2)}x (${slower(m.tab)}); load average ${os.loadavg()[0].toFixed(2)}`);
fs.rmSync(out, { recursive: true, force: true });
