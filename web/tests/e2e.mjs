// The ground station end to end (issue 9), in Debian's headless Chromium driven by playwright-core:
// the page connects to a running `rotorlab web`, its plots update, a viewer cannot command, the
// operator signs in, changes the setpoint and the rig follows, loads parameters, swaps the
// controller, and stops the rig, after which the page says the rig is lost. Screenshots go to
// --out. Usage: node e2e.mjs --url URL --token-file FILE --out DIR [--swap-to NAME]
import { chromium } from 'playwright-core';
import { readFileSync, mkdirSync } from 'node:fs';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => (a.startsWith('--') ? [...acc, [a.slice(2), all[i + 1]]] : acc), []));
const url = args.url, token = readFileSync(args['token-file'], 'utf8').trim(), out = args.out;
const swapTo = args['swap-to'] || 'pid_b';
mkdirSync(out, { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const station = (page) => page.evaluate(() => window.groundStation);

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('dialog', (d) => d.accept());  // the STOP confirmation
  await page.goto(url);

  // 1. Live data: State arrives and the plots change.
  await page.waitForFunction(() => window.groundStation.statesReceived >= 20, null, { timeout: 20000 });
  const canvas = page.locator('#output-plots canvas').first();
  const before = await canvas.evaluate((c) => c.toDataURL());
  const n0 = (await station(page)).statesReceived;
  await page.waitForTimeout(1000);
  const after = await canvas.evaluate((c) => c.toDataURL());
  const n1 = (await station(page)).statesReceived;
  console.log(`[ figure ] ${n1 - n0} State samples in 1 s in the browser`);
  check(n1 - n0 >= 10, 'State keeps arriving in the browser');
  check(before !== after, 'the output plot redraws with new data');
  check(await page.locator('#output-plots canvas').count() === 2, 'one plot per output (TRMS: azimuth, elevation)');
  check((await page.locator('#status-table').innerText()).includes('running'), 'the status panel shows the rig running');
  await page.waitForFunction(() => window.groundStation.events.some((e) => e.kind === 'start'), null, { timeout: 5000 });
  check(true, 'the event log has the daemon\'s start (transient-local history)');

  // 2. A viewer cannot command: the controls are disabled and the bridge refuses anyway.
  check(await page.locator('#setpoint button[type=submit]').isDisabled(), 'a viewer sees the setpoint control disabled');
  await page.evaluate(() => command('reference', { values: [0.5, 0.5] }));
  await page.waitForFunction(() => window.groundStation.replies.length >= 1, null, { timeout: 5000 });
  let reply = (await station(page)).replies.at(-1);
  check(reply.result === 3 && /not authorised/.test(reply.message), `the bridge refuses a viewer's command: ${reply.message}`);

  // 3. A wrong token is refused, the right one makes an operator.
  await page.fill('#token', 'not-the-token');
  await page.click('#signin button');
  await page.waitForFunction(() => /wrong/.test(document.getElementById('reply').textContent), null, { timeout: 5000 });
  check(!(await station(page)).operator, 'a wrong token is refused');
  await page.fill('#token', token);
  await page.click('#signin button');
  await page.waitForFunction(() => window.groundStation.operator, null, { timeout: 5000 });
  check(!(await page.locator('#setpoint button[type=submit]').isDisabled()), 'the operator gets the controls');

  // 4. The setpoint: the rig follows.
  const target = [0.4, 0.1];
  await page.fill('#ref-0', String(target[0]));
  await page.fill('#ref-1', String(target[1]));
  const replies = (await station(page)).replies.length;
  const t0 = Date.now();
  await page.click('#setpoint button[type=submit]');
  await page.waitForFunction((k) => window.groundStation.replies.length > k, replies, { timeout: 10000 });
  reply = (await station(page)).replies.at(-1);
  check(reply.result === 0 && reply.effective_cycle > 0, `the setpoint is applied at cycle ${reply.effective_cycle}`);
  await page.waitForFunction((r) => {
    const s = window.groundStation.lastState;
    return s && Math.abs(s.r[0] - r[0]) < 1e-9 && Math.abs(s.r[1] - r[1]) < 1e-9;
  }, target, { timeout: 5000 });
  check(true, 'State carries the new reference');
  // Followed = settled: every sample of the last 2 s (rig time) within 0.03 rad of the setpoint.
  const band = 0.03, hold_s = 2.0;
  let settledAt = null, last = null, inBandSince = null;
  while (Date.now() - t0 < 60000 && settledAt === null) {
    last = (await station(page)).lastState;
    const inBand = last.y.every((v, i) => Math.abs(v - target[i]) < band);
    if (!inBand) inBandSince = null;
    else if (inBandSince === null) inBandSince = last.t;
    else if (last.t - inBandSince >= hold_s) settledAt = Date.now();
    await page.waitForTimeout(50);
  }
  check(settledAt !== null, `the rig follows the new setpoint: within ${band} rad for ${hold_s} s`);
  if (settledAt !== null) {
    console.log(`[ figure ] setpoint (${target}) held to ${band} rad from ${((settledAt - t0) / 1000 - hold_s).toFixed(1)} s after the click: y = (${last.y.map((v) => v.toFixed(4))})`);
  }
  await page.waitForTimeout(1500);
  await page.screenshot({ path: `${out}/ground-station.png` });

  // 5. Parameters: load those of the active controller.
  await page.click('#params-load');
  await page.waitForFunction(() => document.querySelectorAll('#params-table input').length > 0, null, { timeout: 10000 });
  check(true, `the parameters load (${await page.locator('#params-table input').count()} of them)`);

  // 6. Swap: the controller changes in the stream.
  await page.selectOption('#swap-target', swapTo);
  await page.click('#swap button[type=submit]');
  await page.waitForFunction((name) => window.groundStation.lastState.controller === name, swapTo, { timeout: 10000 })
    .then(() => check(true, `swapped to ${swapTo}`), () => check(false, `swap to ${swapTo}`));
  await page.waitForFunction((name) => window.groundStation.events.some((e) => e.kind === 'swap' && e.message.includes(name)), swapTo, { timeout: 5000 })
    .then(() => check(true, 'the swap is in the event log, with who asked'), () => check(false, 'the swap is in the event log'));
  const swapEvent = (await station(page)).events.find((e) => e.kind === 'swap');
  check(swapEvent && /:web\//.test(swapEvent.source), `the event names the browser: ${swapEvent && swapEvent.source}`);

  // 7. Stop: the rig goes to its safe output and the page says the daemon is gone.
  await page.click('#stop');
  await page.waitForFunction(() => window.groundStation.lost !== null, null, { timeout: 10000 })
    .then(() => check(true, 'after STOP the page reports the rig lost'), () => check(false, 'after STOP the page reports the rig lost'));
  const lost = (await station(page)).lost;
  check(lost && lost.why === 'stopped', `the reason is a clean stop: ${lost && lost.why}`);
  await page.screenshot({ path: `${out}/ground-station-stopped.png` });
  check(pageErrors.length === 0, `no JavaScript errors${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
} finally {
  await browser.close();
}
console.log(failures === 0 ? 'PASS' : `${failures} check(s) failed`);
process.exit(failures === 0 ? 0 : 1);
