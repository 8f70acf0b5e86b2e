#!/usr/bin/env node
// Validates glTF 2.0 files (.gltf or .glb) with the Khronos glTF validator (npm gltf-validator).
//
// Usage:
//   node tests/validate.mjs [options] FILE...
//
//   --modules DIR      where to look for the gltf-validator module (may be repeated). DIR may be
//                      an npm prefix (holding node_modules/) or a node_modules folder itself.
//   --max-warnings N   also fail a file that has more than N warnings (default: no limit)
//   --ignore CODE      ignore one validator issue code, e.g. IO_ERROR (may be repeated)
//   --verbose          print warnings, infos and hints too, not only errors
//   --max-messages N   print at most N issue lines per file (default: all)
//   --probe            print the validator version and exit 0 if the module loads, else exit 3
//
// The module is searched in: $GLTF_VALIDATOR_DIR, the --modules folders, the folder of this
// script (tests/node_modules after `npm install --prefix tests`), and the working directory.
// Install it with, e.g.:
//   npm install --prefix build gltf-validator@2.0.0-dev.3.10
//   GLTF_VALIDATOR_DIR=build node tests/validate.mjs samples/*.glb samples/*.gltf
//
// External buffers and images are resolved relative to each file. Output: one line per file,
//   PATH: errors E, warnings W, infos I, hints H
// then, when the file has errors, "  error codes: CODE..." (each distinct error code once), then
// one line per error ("  error CODE POINTER: MESSAGE"; with --verbose also the other
// severities), at most --max-messages of them. Exit status: 0 when no file has errors (nor more than --max-warnings warnings),
// 1 when some file does, 2 on bad usage or an unreadable file, 3 when the module is not found.
import fs from 'node:fs';
import path from 'node:path';

import { moduleNotFound, moduleRequires } from './gltf_common.mjs';

const kSeverity = ['error', 'warning', 'info', 'hint'];

function usage(message) {
    console.error(`validate.mjs: ${message}`);
    console.error('usage: node validate.mjs [--modules DIR] [--max-warnings N] [--max-messages N] [--ignore CODE] [--verbose] [--probe] FILE...');
    process.exit(2);
}

const args = process.argv.slice(2);
const files = [];
const moduleDirs = [];
const ignored = [];
let maxWarnings = Infinity;
let verbose = false;
let maxMessages = Infinity;
let probe = false;
for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    const value = () => {
        if (i + 1 >= args.length) usage(`${a} needs a value`);
        return args[++i];
    };
    if (a === '--modules') moduleDirs.push(value());
    else if (a === '--max-warnings') {
        maxWarnings = Number(value());
        if (!Number.isInteger(maxWarnings) || maxWarnings < 0) usage('--max-warnings needs a count');
    } else if (a === '--ignore') ignored.push(value());
    else if (a === '--verbose') verbose = true;
    else if (a === '--max-messages') {
        maxMessages = Number(value());
        if (!Number.isInteger(maxMessages) || maxMessages < 0) usage('--max-messages needs a count');
    }
    else if (a === '--probe') probe = true;
    else if (a.startsWith('--')) usage(`unknown option ${a}`);
    else files.push(a);
}

// Finds gltf-validator through a require() rooted in each candidate folder (gltf_common.mjs).
function loadValidator() {
    const tried = [];
    for (const { root, req } of moduleRequires(moduleDirs)) {
        try {
            return { validator: req('gltf-validator'), where: req.resolve('gltf-validator') };
        } catch (e) {
            tried.push(root);
        }
    }
    moduleNotFound('validate.mjs', 'gltf-validator', tried, 'gltf-validator@2.0.0-dev.3.10');
}

const { validator, where } = loadValidator();
if (probe) {
    console.log(`gltf-validator ${validator.version()} (${where})`);
    process.exit(0);
}
if (files.length === 0) usage('no input files');

async function validateFile(file) {
    const full = path.resolve(file);
    const bytes = new Uint8Array(fs.readFileSync(full));
    const options = {
        uri: path.basename(full),
        maxIssues: 0,  // no limit
        externalResourceFunction: (uri) => new Promise((resolve, reject) => {
            const resource = path.resolve(path.dirname(full), decodeURIComponent(uri));
            fs.readFile(resource, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
        }),
    };
    if (ignored.length) options.ignoredIssues = ignored;
    return validator.validateBytes(bytes, options);
}

let failed = false;
for (const file of files) {
    let report;
    try {
        report = await validateFile(file);
    } catch (e) {
        console.log(`${file}: cannot validate: ${e}`);
        failed = true;
        continue;
    }
    const issues = report.issues;
    console.log(`${file}: errors ${issues.numErrors}, warnings ${issues.numWarnings}, ` +
        `infos ${issues.numInfos}, hints ${issues.numHints}`);
    const codes = [...new Set(issues.messages.filter((m) => m.severity === 0).map((m) => m.code))];
    if (codes.length) console.log(`  error codes: ${codes.join(' ')}`);
    let printed = 0;
    for (const m of issues.messages) {
        if (m.severity !== 0 && !verbose) continue;
        if (printed++ >= maxMessages) {
            console.log('  ...');
            break;
        }
        const where_ = m.pointer !== undefined ? ` ${m.pointer}` : (m.offset !== undefined ? ` @${m.offset}` : '');
        console.log(`  ${kSeverity[m.severity] || m.severity} ${m.code}${where_}: ${m.message}`);
    }
    if (issues.numErrors > 0 || issues.numWarnings > maxWarnings) failed = true;
}
process.exit(failed ? 1 : 0);
