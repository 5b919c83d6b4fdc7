//! The database's tables and how each older version is brought up to date. `PRAGMA user_version`
//! holds the version; each migration runs in the transaction that sets it.

use rusqlite::{Connection, Transaction};

/// The newest version; `MIGRATIONS[k]` takes a database from version k to k + 1.
pub const SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

const MIGRATIONS: [&str; 3] = [
    // 1: cases with fields, notes, files and landmarks.
    "CREATE TABLE cases (
        id INTEGER PRIMARY KEY,
        name TEXT NOT NULL,
        created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
        modified TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
     );
     CREATE TABLE fields (
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        key TEXT NOT NULL, value TEXT NOT NULL, PRIMARY KEY (case_id, key)
     );
     CREATE TABLE notes (
        id INTEGER PRIMARY KEY,
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        created TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
        text TEXT NOT NULL
     );
     CREATE INDEX notes_by_case ON notes(case_id);
     CREATE TABLE files (
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        position INTEGER NOT NULL,
        name TEXT NOT NULL,
        hash TEXT NOT NULL,
        size INTEGER NOT NULL,
        linked_path TEXT,
        space TEXT NOT NULL DEFAULT 'LPS',
        PRIMARY KEY (case_id, position)
     );
     CREATE INDEX files_by_hash ON files(hash);
     CREATE TABLE landmarks (
        id INTEGER PRIMARY KEY,
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        file INTEGER NOT NULL DEFAULT 0,
        label TEXT NOT NULL, comment TEXT NOT NULL DEFAULT '',
        x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL
     );
     CREATE INDEX landmarks_by_case ON landmarks(case_id);",
    // 2: measurements, saved views, thumbnails and full-text search.
    "CREATE TABLE measurements (
        id INTEGER PRIMARY KEY,
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        file INTEGER NOT NULL DEFAULT 0,
        kind TEXT NOT NULL, label TEXT NOT NULL, comment TEXT NOT NULL DEFAULT '',
        points TEXT NOT NULL, value REAL NOT NULL, unit TEXT NOT NULL
     );
     CREATE INDEX measurements_by_case ON measurements(case_id);
     CREATE TABLE views (
        id INTEGER PRIMARY KEY,
        case_id INTEGER NOT NULL REFERENCES cases(id) ON DELETE CASCADE,
        name TEXT NOT NULL, state TEXT NOT NULL, thumbnail BLOB
     );
     CREATE INDEX views_by_case ON views(case_id);
     ALTER TABLE cases ADD COLUMN thumbnail BLOB;
     CREATE VIRTUAL TABLE case_text USING fts5(text);",
    // 3: case ids are never reused. SQLite gives a new row the largest id plus one, so removing the
    // newest case handed its id to the next one, and a command still working on the old case
    // (a landmark snapped to its mesh) wrote to the new one. The largest id ever given is kept
    // here; ids removed at the top before this version cannot be known, and start the count.
    "CREATE TABLE case_ids (last INTEGER NOT NULL);
     INSERT INTO case_ids SELECT COALESCE(MAX(id), 0) FROM cases;
     CREATE TRIGGER case_ids_grow AFTER INSERT ON cases BEGIN
        UPDATE case_ids SET last = MAX(last, NEW.id);
     END;",
];

/// The database's version now.
pub fn version(conn: &Connection) -> rusqlite::Result<i64> {
    conn.query_row("PRAGMA user_version", [], |r| r.get(0))
}

/// Runs the migrations from the database's version up to `target`, each in `tx`.
pub fn migrate(tx: &Transaction, target: i64) -> rusqlite::Result<()> {
    let mut v = version(tx)?;
    while v < target {
        tx.execute_batch(MIGRATIONS[v as usize])?;
        if v + 1 == 2 {
            // Cases made before search existed get their text indexed.
            let ids: Vec<i64> =
                tx.prepare("SELECT id FROM cases")?.query_map([], |r| r.get(0))?.collect::<Result<_, _>>()?;
            for id in ids {
                crate::library::reindex(tx, id)?;
            }
        }
        v += 1;
        tx.pragma_update(None, "user_version", v)?;
    }
    Ok(())
}
