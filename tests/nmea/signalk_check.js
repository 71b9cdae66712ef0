// Reads NMEA 0183 sentences (one a line, file given as the argument) and prints, one JSON line
// per sentence, what Signal K makes of it: the parser's navigation.* values (its checksum check
// included), and for XDR, which the parser does not map, the sentence Signal K's own
// NMEA 0183 encoder writes for the same pitch and roll, so the layout can be compared field by field.
'use strict';
const fs = require('fs');
const path = require('path');
const Parser = require('@signalk/nmea0183-signalk');
// The encoder's sentence modules are not in its package exports: reach the file itself.
const encoderDir = path.dirname(require.resolve('@signalk/signalk-to-nmea0183/package.json'));
const xdrEncoder = require(path.join(encoderDir, 'dist', 'sentences', 'XDRNA.js')).default({});

const parser = new Parser();
const lines = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter((l) => l.trim().length > 0);
for (const raw of lines) {
  const sentence = raw.replace(/\r$/, '');
  const out = { sentence, values: {} };
  try {
    const delta = parser.parse(sentence);
    if (delta) {
      for (const update of delta.updates) {
        for (const v of update.values) out.values[v.path] = v.value;
      }
    }
    const fields = sentence.split('*')[0].split(',');
    if (fields[0].endsWith('XDR') && fields.length === 9) {
      const rad = (deg) => (Number(deg) * Math.PI) / 180;
      out.signalk_xdr = xdrEncoder.f({ pitch: rad(fields[2]), roll: rad(fields[6]) });
    }
  } catch (e) {
    out.error = String(e.message || e);
  }
  process.stdout.write(JSON.stringify(out) + '\n');
}
