// The raters' page in a real browser: Debian's headless Chromium, driven by playwright-core
// (no browser of its own). Builds two kits from the fixture (acr with a second question,
// and ab), opens each page from disk (file://), enters a rater ID, plays and answers every
// stimulus, reloads midway and carries on, exports the CSV and checks it against what was
// clicked, and that the page asked the network for nothing.
//
//   node page_test.mjs VOICEFACE SOURCE_DIR WORK_DIR DEPS_DIR [--screenshot FILE.png]
//
// DEPS_DIR holds node_modules/playwright-core (npm ci of tests/review/package.json). With
// --screenshot it only builds the acr kit and saves the page mid-test (docs/images).
// Exits 1 with a message when anything is missing or wrong: CI installs chromium and node.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [voiceface, sourceDir, workDir, depsDir] = process.argv.slice(2);
const screenshotAt = process.argv.indexOf('--screenshot');
const screenshot = screenshotAt > 0 ? path.resolve(process.argv[screenshotAt + 1]) : null;
const CHROMIUM = process.env.VOICEFACE_CHROMIUM || '/usr/bin/chromium';

function fail(message) {
  console.error('FAIL: ' + message);
  process.exit(1);
}
function check(condition, message) {
  if (!condition) fail(message);
}
if (!voiceface || !depsDir) fail('usage: node page_test.mjs VOICEFACE SOURCE_DIR WORK_DIR DEPS_DIR [--screenshot FILE]');
check(fs.existsSync(CHROMIUM), `no Chromium at ${CHROMIUM}: install Debian's chromium package (.ci/install-deps does)`);
let chromium;
try {
  ({ chromium } = createRequire(path.join(path.resolve(depsDir), 'package.json'))('playwright-core'));
} catch (e) {
  fail(`playwright-core is not installed in ${depsDir} (npm ci there, from tests/review/package.json): ${e.message}`);
}

// ---- two kits on three short fixture clips
fs.rmSync(workDir, { recursive: true, force: true });
fs.mkdirSync(workDir, { recursive: true });
const data = path.join(sourceDir, 'tests', 'data', 'ravdess');
const takes = ['01', '02', '03'].map((actor) => ({
  flac: path.join(data, 'audio', `Actor_${actor}`, `03-01-03-01-01-01-${actor}.flac`),
  track: path.join(data, 'openface', `01-01-03-01-01-01-${actor}.csv`),
  wav: `clip${actor}.wav`,
}));
let list = 'audio,track\n';
for (const t of takes) {
  // 1.2 s of each take keeps the test short; the tracks are longer and get cut to fit.
  execFileSync('sox', [t.flac, path.join(workDir, t.wav), 'trim', '0', '1.2']);
  list += `${t.wav},${t.track}\n`;
}
fs.writeFileSync(path.join(workDir, 'clips.csv'), list);

function build(name, extra) {
  const kit = path.join(workDir, name);
  // Small faces keep the test quick; the screenshot shows them at a size people watch.
  execFileSync(voiceface, ['--quiet', 'review', 'build', '--out', kit, '--clips', path.join(workDir, 'clips.csv'),
    '--size', screenshot ? '320x320' : '128x128', '--raters', '4', '--seed', '7', ...extra], { stdio: 'inherit' });
  return kit;
}

async function rate(kit, rater, answerFor, { reloadAfter, shot }) {
  const manifest = JSON.parse(fs.readFileSync(path.join(kit, 'experimenter', 'kit.json'), 'utf8'));
  const sequence = manifest.orders[rater];
  const questions = manifest.questions.map((q) => q.id);
  const profile = fs.mkdtempSync(path.join(workDir, 'profile-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1100, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    const requests = [];
    page.on('request', (r) => requests.push(r.url()));
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    const url = pathToFileURL(path.join(kit, 'raters', 'index.html')).href;
    await page.goto(url);

    // A wrong ID is refused.
    await page.fill('#rater-id', 'nobody');
    await page.click('#start-button');
    check((await page.textContent('#start-message')).includes('not part of this test'), 'an unknown rater ID was not refused');

    const start = async () => {
      await page.fill('#rater-id', rater.toUpperCase());  // IDs are matched case-insensitively
      await page.click('#start-button');
    };
    await start();
    const clicked = [];
    const shown = [];
    for (let i = 0; i < sequence.length; i++) {
      if (i === reloadAfter) {
        await page.reload();
        const welcome = await page.textContent('#welcome-back');
        check(welcome.includes(`${i} of ${sequence.length}`), `after a reload the page says "${welcome}", not ${i} of ${sequence.length} done`);
        check((await page.inputValue('#rater-id')) === rater, 'after a reload the rater ID is not filled in');
        await start();
      }
      await page.waitForSelector('#trial:not(.hidden)');
      const stimulus = await page.getAttribute('#video', 'data-stimulus');
      shown.push(stimulus);
      check((await page.textContent('#count')) === `Clip ${i + 1} of ${sequence.length}`, `the counter at clip ${i + 1} is wrong`);
      // Nothing can be answered, nor skipped, before the clip has played once.
      check(await page.isDisabled('#next-button'), `clip ${i + 1}: Next is enabled before the clip has played`);
      check(await page.isDisabled(`.scale button >> nth=0`), `clip ${i + 1}: answers are enabled before the clip has played`);
      await page.click('#play-button');
      await page.waitForFunction(() => document.querySelector('#play-button').textContent === 'Play again' &&
        !document.querySelector('#play-button').disabled, null, { timeout: 20000 });
      if (shot && i === 1) {
        await page.click(`.scale[data-question="overall"] button[data-value="4"]`);
        await page.screenshot({ path: shot, fullPage: true });
      }
      for (const q of questions) {
        const answer = answerFor(i, q);
        await page.click(`.scale[data-question="${q}"] button[data-value="${answer}"]`);
        clicked.push({ stimulus, question: q, answer });
      }
      check(await page.isEnabled('#next-button'), `clip ${i + 1}: Next is not enabled once every question is answered`);
      await page.click('#next-button');
    }
    await page.waitForSelector('#end:not(.hidden)');
    check(JSON.stringify(shown) === JSON.stringify(sequence), `the page showed ${shown} instead of ${rater}'s sequence ${sequence}`);
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-button')]);
    check(download.suggestedFilename() === `ratings-${rater}.csv`, `the export is named ${download.suggestedFilename()}`);
    const saved = path.join(workDir, `${path.basename(kit)}-ratings-${rater}.csv`);
    await download.saveAs(saved);
    const lines = fs.readFileSync(saved, 'utf8').trim().split('\n');
    check(lines[0] === 'rater,stimulus,question,answer,response_ms', `the CSV header is "${lines[0]}"`);
    check(lines.length - 1 === clicked.length, `the CSV has ${lines.length - 1} rows for ${clicked.length} answers`);
    lines.slice(1).forEach((line, k) => {
      const [r, stimulus, question, answer, ms] = line.split(',');
      const want = clicked[k];
      check(r === rater && stimulus === want.stimulus && question === want.question && answer === want.answer,
        `CSV row ${k + 1} is "${line}", but ${want.stimulus} ${want.question} was answered ${want.answer}`);
      check(/^\d+$/.test(ms), `CSV row ${k + 1}: response_ms "${ms}" is not a whole number of milliseconds`);
    });
    const outside = requests.filter((u) => !u.startsWith('file:') && !u.startsWith('blob:') && !u.startsWith('data:'));
    check(outside.length === 0, `the page asked the network for ${outside.join(', ')}`);
    check(errors.length === 0, `the page threw: ${errors.join('; ')}`);
    console.log(`ok: ${path.basename(kit)}: ${rater} rated ${sequence.length} stimuli (reload after ${reloadAfter}), CSV matches`);
    return saved;
  } finally {
    await context.close();
  }
}

const acr = build('kit-acr', ['--condition', 'truth=truth', '--condition', 'ours=model:', '--condition', 'loud=loudness',
  '--trap', 'frozen=still', '--question', 'fit=How well does the mouth fit the voice?']);
if (screenshot) {
  await rate(acr, 'r01', (i, q) => String(q === 'overall' ? 5 - (i % 5) : 1 + (i % 5)), { reloadAfter: -1, shot: screenshot });
  console.log(`ok: screenshot ${screenshot}`);
  process.exit(0);
}
await rate(acr, 'r02', (i, q) => String(q === 'overall' ? 5 - (i % 5) : 1 + ((i + 2) % 5)), { reloadAfter: 4 });
const ab = build('kit-ab', ['--design', 'ab', '--condition', 'truth=truth', '--condition', 'loud=loudness', '--trap', 'late=offset:+300']);
const sides = ['left', 'right', 'none'];
await rate(ab, 'r03', (i) => sides[i % 3], { reloadAfter: 2 });
console.log('ok: the raters\' page works in Chromium');
