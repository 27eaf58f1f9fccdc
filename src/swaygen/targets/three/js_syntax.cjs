// `node --check` for many ES modules in one process (swaygen's three.js validator).
//
// Reads [{"file": path, "text": source}, ...] as JSON on stdin and writes one JSON array on
// stdout, in the same order: {"ok": true}, or {"ok": false, "line": N | null, "message": "..."}.
// Run it as `node --experimental-vm-modules --no-warnings js_syntax.cjs`.
//
// A vm.SourceTextModule is what `node --check` builds for an .mjs file (a ModuleWrap: V8
// parses the text with the module goal and links nothing, runs nothing), so it finds the same
// first error with the same message. V8 keeps that error's line only in node's private
// "arrow" text, which node puts in front of the stack of an error that ends a thread: a file
// that fails is parsed once more in a worker thread that lets the error end it.
"use strict";

const fs = require("node:fs");
const vm = require("node:vm");
const { Worker } = require("node:worker_threads");

const REPARSE = `
const { workerData } = require("node:worker_threads");
new (require("node:vm").SourceTextModule)(workerData.text, { identifier: workerData.file });
`;

function located(job) {
  return new Promise((resolve) => {
    const worker = new Worker(REPARSE, { eval: true, workerData: job });
    let error = null;
    worker.on("error", (e) => {
      error = e;
    });
    worker.on("exit", () => resolve(error));
  });
}

// The arrow text starts `<identifier>:<line>`; the identifier is the file's own path.
function lineOf(stack, file) {
  const first = String(stack).split("\n", 1)[0];
  if (!first.startsWith(file + ":")) return null;
  const line = Number(first.slice(file.length + 1));
  return Number.isInteger(line) ? line : null;
}

async function main() {
  const jobs = JSON.parse(fs.readFileSync(0, "utf8"));
  const results = [];
  for (const job of jobs) {
    let error = null;
    try {
      new vm.SourceTextModule(job.text, { identifier: job.file });
    } catch (e) {
      error = e;
    }
    if (error === null) {
      results.push({ ok: true });
      continue;
    }
    const again = await located(job);
    const line = again && again.stack ? lineOf(again.stack, job.file) : null;
    results.push({ ok: false, line, message: `${error.name}: ${error.message}` });
  }
  process.stdout.write(JSON.stringify(results));
}

main();
