// Tokenise .prim files with the extension's TextMate grammar, as VS Code does
// (vscode-textmate and vscode-oniguruma, the dev dependencies: npm install first).
//
//   node scripts/tokenize.js FILE...          a summary: tokens per scope, words left unscoped
//   node scripts/tokenize.js --json FILE...   every token: {file: [[line, start, end, [scopes]], ...]}
//
// bench/dev/textmate_check.py compares the result with the language server's semantic tokens.
"use strict";

const fs = require("fs");
const path = require("path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const GRAMMAR = path.join(__dirname, "..", "syntaxes", "prim.tmLanguage.json");

async function loadGrammar() {
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve("vscode-oniguruma")), "onig.wasm"));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) =>
      scopeName === "source.prim" ? vsctm.parseRawGrammar(fs.readFileSync(GRAMMAR, "utf8"), GRAMMAR) : null,
  });
  return registry.loadGrammar("source.prim");
}

function tokenize(grammar, text) {
  const out = [];
  let stack = vsctm.INITIAL;
  text.split("\n").forEach((line, i) => {
    const r = grammar.tokenizeLine(line, stack);
    for (const t of r.tokens) {
      out.push([i, t.startIndex, Math.min(t.endIndex, line.length), t.scopes]);
    }
    stack = r.ruleStack;
  });
  return out;
}

async function main(argv) {
  const json = argv[0] === "--json";
  const files = json ? argv.slice(1) : argv;
  if (!files.length) {
    console.error("usage: node scripts/tokenize.js [--json] FILE...");
    return 2;
  }
  const grammar = await loadGrammar();
  const result = {};
  let unscoped = 0;
  for (const f of files) {
    const text = fs.readFileSync(f, "utf8");
    const toks = tokenize(grammar, text);
    result[f] = toks;
    if (json) continue;
    const lines = text.split("\n");
    const counts = {};
    const bare = new Set();
    for (const [ln, s, e, scopes] of toks) {
      const word = lines[ln].slice(s, e);
      const leaf = scopes[scopes.length - 1];
      counts[leaf] = (counts[leaf] || 0) + 1;
      if (scopes.length === 1) {
        for (const w of word.match(/[A-Za-z_][A-Za-z0-9_]*|[0-9.]+/g) || []) bare.add(w);
      }
    }
    unscoped += bare.size;
    const top = Object.entries(counts).sort((a, b) => b[1] - a[1]).slice(0, 8)
      .map(([k, v]) => `${k} ${v}`).join(", ");
    console.log(`${f}: ${toks.length} tokens (${top})`);
    console.log(`  words with no scope but the file's: ${[...bare].sort().join(" ") || "none"}`);
  }
  if (json) process.stdout.write(JSON.stringify(result));
  return 0;
}

// exitCode, not exit(): a large --json output to a pipe is written out first
main(process.argv.slice(2)).then((code) => { process.exitCode = code; }, (err) => {
  console.error(err);
  process.exitCode = 1;
});
