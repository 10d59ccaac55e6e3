-- A ViRep archive as schema version 1 wrote it (before tags, lineage, fleet tables).
-- Used by tests/unit/storage/sqlite_store_test.cc to check the upgrade to the current version.
CREATE TABLE scenes (
  id INTEGER PRIMARY KEY, name TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE, json TEXT NOT NULL);
CREATE TABLE demonstrations (
  id INTEGER PRIMARY KEY,
  scene_id INTEGER NOT NULL REFERENCES scenes(id),
  operator TEXT NOT NULL, started REAL NOT NULL, ended REAL,
  status TEXT NOT NULL CHECK (status IN ('recording', 'complete', 'interrupted')),
  parameters TEXT NOT NULL DEFAULT '{}', notes TEXT NOT NULL DEFAULT '',
  source TEXT NOT NULL DEFAULT '');
CREATE TABLE samples (
  demonstration_id INTEGER NOT NULL REFERENCES demonstrations(id) ON DELETE CASCADE,
  seq INTEGER NOT NULL, t REAL NOT NULL,
  dx REAL, dy REAL, dz REAL, dqw REAL, dqx REAL, dqy REAL, dqz REAL,
  px REAL, py REAL, pz REAL, pqw REAL, pqx REAL, pqy REAL, pqz REAL,
  fx REAL, fy REAL, fz REAL, mx REAL, my REAL, mz REAL,
  buttons INTEGER NOT NULL, state TEXT NOT NULL,
  PRIMARY KEY (demonstration_id, seq)) WITHOUT ROWID;
CREATE TABLE runs (
  demonstration_id INTEGER NOT NULL REFERENCES demonstrations(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL, first INTEGER NOT NULL, last INTEGER NOT NULL, state TEXT NOT NULL,
  stable INTEGER NOT NULL, PRIMARY KEY (demonstration_id, idx)) WITHOUT ROWID;
CREATE TABLE programs (
  id INTEGER PRIMARY KEY,
  demonstration_id INTEGER NOT NULL REFERENCES demonstrations(id) ON DELETE CASCADE,
  version INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('draft', 'validated', 'approved', 'released', 'retired')),
  ir TEXT NOT NULL, sha256 TEXT NOT NULL, generator_version TEXT NOT NULL,
  parameters TEXT NOT NULL, created REAL NOT NULL,
  UNIQUE (demonstration_id, version));
INSERT INTO scenes VALUES (1, 'old scene', 'abc123', '{"format":"virep-scene/1"}');
INSERT INTO demonstrations VALUES (1, 1, 'Ada', 1700000000.0, 1700000010.0, 'complete', '{}', 'first session', 'old.csv');
INSERT INTO demonstrations VALUES (2, 1, 'Bob', 1700000100.0, NULL, 'recording', '{}', '', 'live');
INSERT INTO samples VALUES (1, 0, 0.000, 0.1, 0.2, 0.3, 1, 0, 0, 0, 0.1, 0.2, 0.3, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 'N');
INSERT INTO samples VALUES (1, 1, 0.001, 0.1, 0.2, 0.29, 1, 0, 0, 0, 0.1, 0.2, 0.29, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 'E/F,7');
INSERT INTO samples VALUES (2, 0, 0.000, 0.5, 0.5, 0.5, 1, 0, 0, 0, 0.5, 0.5, 0.5, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 'N');
INSERT INTO runs VALUES (1, 0, 0, 0, 'N', 1);
INSERT INTO runs VALUES (1, 1, 1, 1, 'E/F,7', 1);
INSERT INTO programs VALUES (1, 1, 1, 'released', '{"format":"virep-program/1"}', 'deadbeef', '0.0.9', '{}', 1700000020.0);
PRAGMA user_version = 1;
