// The map database (maps/map_database.h): every field round-trips
// bit-exactly; edits, undo and redo are transactions that rewrite only what
// changed; read-only opening touches nothing; foreign, empty, truncated,
// newer and damaged files, write-protected files and full disks give one
// InputError naming the file and leave it as it was. The crash tests are in
// map_database_crash_test.cpp.
#include "maps/map_database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <fstream>

#include "maps/map_database_schema.h"
#include "maps/map_file.h"
#include "map_database_support.h"

namespace facet::maps {
namespace {

using namespace facet::test;

TEST(MapDatabase, RoundTripsEveryFieldBitExactly) {
  TempDir dir;
  Map map = randomMap(3);
  map.models[0].id = 17;  // ids are not indices
  map.params.push_back({"negative.zero", -0.0});
  map.camera.cx = 159.75 + 1e-12;
  saveMapDatabase(map, dir / "m.facetmap");
  expectSameMap(map, loadMapDatabase(dir / "m.facetmap"));
  EXPECT_EQ(listing(dir), std::vector<std::string>{"m.facetmap"}) << "no -wal, -shm or .tmp left behind";
  MapDatabase db = MapDatabase::open(dir / "m.facetmap");
  EXPECT_FALSE(db.readOnly());
  EXPECT_EQ(db.schemaVersion(), kMapSchemaVersion);
  expectSameMap(map, db.load());
  EXPECT_EQ(db.integrityProblem(), "");
  EXPECT_TRUE(db.history().empty());
}

TEST(MapDatabase, FileCarriesTheDocumentedPragmas) {
  TempDir dir;
  saveMapDatabase(randomMap(2), dir / "m.facetmap");
  EXPECT_EQ(sqlScalar(dir / "m.facetmap", "PRAGMA application_id"), std::to_string(schema::kApplicationId));
  EXPECT_EQ(sqlScalar(dir / "m.facetmap", "PRAGMA user_version"), std::to_string(kMapSchemaVersion));
  EXPECT_EQ(sqlScalar(dir / "m.facetmap", "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(sqlScalar(dir / "m.facetmap", "SELECT count(*) FROM local_model"), "2");
  EXPECT_EQ(readFile(dir / "m.facetmap").substr(0, 16), std::string("SQLite format 3\0", 16));
}

TEST(MapDatabase, CreateRefusesAnExistingFileAndEmptyMapsWork) {
  TempDir dir;
  MapDatabase db = MapDatabase::create(dir / "m.facetmap", Map{});
  EXPECT_TRUE(db.load().models.empty());
  EXPECT_INPUT_ERROR(MapDatabase::create(dir / "m.facetmap", Map{}), (dir / "m.facetmap").string(), "already exists");
}

TEST(MapDatabase, LoadAnyMapTellsTheFormatsApart) {
  TempDir dir;
  const Map map = randomMap(2);
  saveMapDatabase(map, dir / "m.facetmap");
  saveMap(map, dir / "m.fmap");
  expectSameMap(map, loadAnyMap(dir / "m.facetmap"));
  expectSameMap(map, loadAnyMap(dir / "m.fmap"));
  // The earlier format converts: load it, save it as a database.
  saveMapDatabase(loadAnyMap(dir / "m.fmap"), dir / "converted.facetmap");
  expectSameMap(map, loadMapDatabase(dir / "converted.facetmap"));
  const fs::path v1 = test::sourceDir() / "tests" / "golden" / "map_v1_small.fmap";
  EXPECT_EQ(loadAnyMap(v1).models.at(0).notes, "Flur\n");
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "m.fmap"), (dir / "m.fmap").string(),
                     "is a map file of the earlier FACETMAP format, not a map database");
  writeText(dir / "notes.txt", "kitchen map, see README\n");
  EXPECT_INPUT_ERROR(loadAnyMap(dir / "notes.txt"), "not a Facet map (neither a map database nor a FACETMAP file)");
}

// ------------------------------------------------------------ edits

TEST(MapDatabaseEdits, RenameFlagAddRemoveUndoRedo) {
  TempDir dir;
  const Map s0 = randomMap(3);
  MapDatabase db = MapDatabase::create(dir / "m.facetmap", s0);

  Map s1 = s0;
  s1.models[1].name = "Kitchen";
  s1.models[1].edited_utc = "2026-12-18T14:20:00Z";
  const EditRecord r1 = db.commitEdit("rename", "renamed local model 1 to \"Kitchen\"", {change(s0, s1, 1)});
  EXPECT_EQ(r1.kind, "rename");
  EXPECT_FALSE(r1.undone);
  expectSameMap(s1, db.load());

  Map s2 = s1;
  s2.models[2].surfaces[1].ignored = !s2.models[2].surfaces[1].ignored;
  s2.models[2].lines[0].label = "door frame";
  const std::string features_before = sqlScalar(dir / "m.facetmap", "SELECT hex(features) FROM local_model WHERE id = 2");
  db.commitEdit("flag", "flagged a surface", {change(s1, s2, 2)});
  expectSameMap(s2, db.load());
  EXPECT_EQ(sqlScalar(dir / "m.facetmap", "SELECT hex(features) FROM local_model WHERE id = 2"), features_before)
      << "flags live in feature_annotation; the features blob is not rewritten";

  // Remove model 0 and add a new one (id 9) in one edit.
  Map s3 = s2;
  LocalModel added = s0.models[0];
  added.id = 9;
  added.name = "merged";
  s3.models.erase(s3.models.begin());
  s3.models.push_back(added);
  db.commitEdit("merge", "merged", {{0, s2.models[0], std::nullopt}, {9, std::nullopt, added}});
  expectSameMap(s3, db.load());
  ASSERT_EQ(db.history().size(), 3u);

  std::vector<ModelChange> applied;
  auto u = db.undo(&applied);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->kind, "merge");
  EXPECT_TRUE(u->undone);
  ASSERT_EQ(applied.size(), 2u);
  EXPECT_EQ(applied[0].id, 9) << "undone in reverse order";
  EXPECT_FALSE(applied[0].after.has_value());
  EXPECT_EQ(applied[1].id, 0);
  EXPECT_TRUE(applied[1].after.has_value());
  expectSameMap(s2, db.load());  // model 0 is back in its place
  ASSERT_TRUE(db.undo());
  expectSameMap(s1, db.load());
  ASSERT_TRUE(db.redo(&applied));
  ASSERT_EQ(applied.size(), 1u);
  EXPECT_EQ(applied[0].after->lines[0].label, "door frame");
  expectSameMap(s2, db.load());
  ASSERT_TRUE(db.undo());
  ASSERT_TRUE(db.undo());
  expectSameMap(s0, db.load());
  EXPECT_FALSE(db.undo()) << "nothing before the first edit";
  ASSERT_TRUE(db.redo());
  expectSameMap(s1, db.load());
  const auto h = db.history();
  ASSERT_EQ(h.size(), 3u);
  EXPECT_FALSE(h[0].undone);
  EXPECT_TRUE(h[1].undone);
  EXPECT_TRUE(h[2].undone);

  // A new edit drops the redo stack.
  Map s4 = s1;
  s4.models[0].notes = "new notes";
  db.commitEdit("notes", "edited notes", {change(s1, s4, 0)});
  ASSERT_EQ(db.history().size(), 2u);
  EXPECT_FALSE(db.redo());
  expectSameMap(s4, MapDatabase::open(dir / "m.facetmap", OpenMode::kReadOnly).load());
  EXPECT_EQ(db.integrityProblem(), "");
}

TEST(MapDatabaseEdits, ReplaceAllIsLoggedAndUndoStopsThere) {
  TempDir dir;
  const Map a = randomMap(2), b = randomMap(4, 99);
  MapDatabase db = MapDatabase::create(dir / "m.facetmap", a);
  Map a1 = a;
  a1.models[0].name = "x";
  db.commitEdit("rename", "renamed", {change(a, a1, 0)});
  db.replaceAll(b, "import", "imported b");
  expectSameMap(b, db.load());
  const auto h = db.history();
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[1].kind, "import");
  EXPECT_FALSE(db.undo()) << "the map before a whole-map replacement is not kept";
  expectSameMap(b, db.load());
}

TEST(MapDatabaseEdits, MismatchedOrInvalidEditsChangeNothing) {
  TempDir dir;
  const Map s0 = randomMap(2);
  MapDatabase db = MapDatabase::create(dir / "m.facetmap", s0);
  const std::string path = (dir / "m.facetmap").string();
  Map stale = s0;
  stale.models[1].name = "not what the file holds";
  Map s1 = s0;
  s1.models[1].name = "B";
  EXPECT_INPUT_ERROR(db.commitEdit("rename", "x", {{1, stale.models[1], s1.models[1]}}), path,
                     "the edit's state before does not match local model id 1");
  EXPECT_INPUT_ERROR(db.commitEdit("add", "x", {{0, std::nullopt, s1.models[0]}}), path,
                     "does not match local model id 0");
  Map bad = s0;
  bad.models[0].surfaces[0].outline_triangles.push_back(1000);
  EXPECT_INPUT_ERROR(db.commitEdit("edit", "x", {change(s0, bad, 0)}), path,
                     "cannot save an invalid edit: local model id 0 surface 0: outline has");
  EXPECT_THROW(db.commitEdit("x", "x", {{3, std::nullopt, std::nullopt}}), std::invalid_argument);
  expectSameMap(s0, db.load());
  EXPECT_TRUE(db.history().empty());
}

TEST(MapDatabaseEdits, SizeReportCountsTheParts) {
  TempDir dir;
  const Map s0 = randomMap(3);
  MapDatabase db = MapDatabase::create(dir / "m.facetmap", s0);
  Map s1 = s0;
  s1.models[2].name = "r";
  db.commitEdit("rename", "r", {change(s0, s1, 2)});
  const auto r = db.sizeReport();
  EXPECT_EQ(r.models, 3u);
  size_t features = 0, jpeg = 0;
  for (const auto& lm : s0.models) features += encodeModelFeatures(lm).size(), jpeg += lm.thumbnail_jpeg.size();
  EXPECT_EQ(r.feature_bytes, features);
  EXPECT_EQ(r.thumbnail_bytes, jpeg);
  // A rename leaves outlines, samples, histograms and the thumbnail alone:
  // the log holds both records without them (schema: shared_heavy).
  auto light = [](recognition::LocalModel m) {
    m.thumbnail_jpeg.clear();
    for (auto& s : m.surfaces) s.outline_m.clear(), s.outline_triangles.clear(), s.samples_m.clear(), s.descriptor = {};
    return m;
  };
  EXPECT_EQ(r.log_bytes, encodeLocalModel(light(s0.models[2])).size() + encodeLocalModel(light(s1.models[2])).size());
  EXPECT_LT(r.log_bytes, encodeLocalModel(s0.models[2]).size() + encodeLocalModel(s1.models[2]).size());
  // ... and undo and redo put the stored heavy parts back.
  ASSERT_TRUE(db.undo().has_value());
  expectSameMap(s0, db.load());
  ASSERT_TRUE(db.redo().has_value());
  expectSameMap(s1, db.load());
  EXPECT_GT(r.annotation_bytes, 0u);
  EXPECT_GE(r.file_bytes, features + jpeg + r.log_bytes);
}

// ------------------------------------------------------------ read-only

TEST(MapDatabaseReadOnly, OpeningTouchesNothingAndEditsAreRefused) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const Map map = randomMap(2);
  saveMapDatabase(map, path);
  const FileState before = fileState(path);
  {
    MapDatabase db = MapDatabase::open(path, OpenMode::kReadOnly);
    EXPECT_TRUE(db.readOnly());
    expectSameMap(map, db.load());
    EXPECT_EQ(db.integrityProblem(), "");
    EXPECT_EQ(listing(dir), std::vector<std::string>{"m.facetmap"}) << "no -wal or -shm created";
    Map renamed = map;
    renamed.models[0].name = "x";
    EXPECT_INPUT_ERROR(db.commitEdit("rename", "x", {change(map, renamed, 0)}), path.string(),
                       "the map is read-only");
    EXPECT_INPUT_ERROR(db.replaceAll(renamed), "the map is read-only");
    EXPECT_INPUT_ERROR(db.undo(), "the map is read-only");
  }
  expectSameMap(map, loadMapDatabase(path));
  EXPECT_EQ(fileState(path), before);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"m.facetmap"});
}

TEST(MapDatabaseReadOnly, WriteProtectedFileOpensReadOnlyEvenForRoot) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const Map map = randomMap(2);
  saveMapDatabase(map, path);
  ASSERT_EQ(::chmod(path.c_str(), 0444), 0);
  const FileState before = fileState(path);
  {
    MapDatabase db = MapDatabase::open(path, OpenMode::kReadWrite);
    EXPECT_TRUE(db.readOnly());
    expectSameMap(map, db.load());
    Map renamed = map;
    renamed.models[1].name = "x";
    EXPECT_INPUT_ERROR(db.commitEdit("rename", "x", {change(map, renamed, 1)}), path.string(),
                       "the map is read-only (opened read-only, or the file is write-protected)");
  }
  EXPECT_EQ(fileState(path), before);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"m.facetmap"});
}

// A writer has the map open (its -wal and -shm exist, changes not yet
// checkpointed): a read-only open sees its committed edits.
TEST(MapDatabaseReadOnly, SeesCommittedEditsStillInTheWal) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const Map s0 = randomMap(2);
  MapDatabase writer = MapDatabase::create(path, s0);
  Map s1 = s0;
  s1.models[0].name = "in the wal";
  writer.commitEdit("rename", "x", {change(s0, s1, 0)});
  ASSERT_GT(fs::file_size(path.string() + "-wal"), 0u);
  expectSameMap(s1, loadMapDatabase(path));
}

// ------------------------------------------------------------ bad input

TEST(MapDatabaseErrors, MissingFolderEmptyForeignFiles) {
  TempDir dir;
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "nope.facetmap"), (dir / "nope.facetmap").string() + ": no such file");
  EXPECT_INPUT_ERROR(MapDatabase::open(dir.path()), dir.path().string() + ": is a folder, not a map database");
  writeText(dir / "empty.facetmap", "");
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "empty.facetmap"), (dir / "empty.facetmap").string() + ": an empty file");
  writeText(dir / "image.facetmap", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16) + std::string(200, 'x'));
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "image.facetmap"), (dir / "image.facetmap").string() +
                                                                    ": not a Facet map (neither a map database");
  writeText(dir / "text.facetmap", "local model 3: kitchen\n");
  EXPECT_INPUT_ERROR(loadMapDatabase(dir / "text.facetmap"), "text.facetmap: not a Facet map");
  // Another program's SQLite database.
  sqlExec(dir / "other.db", "CREATE TABLE t(x); INSERT INTO t VALUES (1);");
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "other.db"),
                     (dir / "other.db").string() + ": not a Facet map database (a SQLite database of another program)");
  EXPECT_INPUT_ERROR(saveMapDatabase(randomMap(1), dir / "no" / "m.facetmap"), "the folder", "does not exist");
}

TEST(MapDatabaseErrors, TruncatedFile) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  saveMapDatabase(randomMap(3), path);
  const std::string bytes = readFile(path);
  ASSERT_GT(bytes.size(), 8192u);
  writeText(dir / "half.facetmap", bytes.substr(0, bytes.size() / 2));
  EXPECT_INPUT_ERROR(MapDatabase::open(dir / "half.facetmap"), (dir / "half.facetmap").string(),
                     "truncated: the file holds " + std::to_string(bytes.size() / 2) + " bytes but its header says " +
                         std::to_string(bytes.size()));
  writeText(dir / "head.facetmap", bytes.substr(0, 60));
  EXPECT_INPUT_ERROR(loadAnyMap(dir / "head.facetmap"), "truncated: the file ends at byte 60, inside the database header");
}

TEST(MapDatabaseErrors, NewerSchemaIsRefusedAndTheFileUntouched) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  saveMapDatabase(randomMap(2), path);
  sqlExec(path, "PRAGMA user_version = 7");
  const FileState before = fileState(path);
  for (OpenMode mode : {OpenMode::kReadWrite, OpenMode::kReadOnly})
    EXPECT_INPUT_ERROR(MapDatabase::open(path, mode), path.string(),
                       "map database schema version 7 is newer than this Facet reads (1); update Facet");
  EXPECT_EQ(fileState(path), before);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"m.facetmap"});
}

TEST(MapDatabaseErrors, CorruptFeaturesBlobNamesTheLocalModel) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const Map map = randomMap(3);
  saveMapDatabase(map, path);
  const std::string hex_before = sqlScalar(path, "SELECT hex(features) FROM local_model WHERE id = 1");
  // Flip one byte in the middle of local model 1's features, as a bad
  // sector or a stray write would (the CRC column stays).
  flipBlobByte(path, "features", 1, 100);
  ASSERT_NE(sqlScalar(path, "SELECT hex(features) FROM local_model WHERE id = 1"), hex_before) << "not damaged";
  const std::string expected = "local model id 1 (\"" + map.models[1].name + "\"): its features are damaged";
  EXPECT_INPUT_ERROR(loadMapDatabase(path), path.string(), expected);
  MapDatabase db = MapDatabase::open(path);
  EXPECT_NE(db.integrityProblem().find(expected), std::string::npos) << db.integrityProblem();
}

TEST(MapDatabaseErrors, GarbageInsideThePagesIsCaught) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  saveMapDatabase(randomMap(3), path);
  std::string bytes = readFile(path);
  const size_t page = size_t(uint8_t(bytes[16])) << 8 | uint8_t(bytes[17]);  // the header's page size
  ASSERT_GE(bytes.size(), 3 * page);
  for (size_t i = 0; i < page; ++i) bytes[page + i] = char(0xA5 ^ i);  // all of page 2
  writeText(dir / "bad.facetmap", bytes);
  try {
    MapDatabase db = MapDatabase::open(dir / "bad.facetmap");
    const std::string problem = db.integrityProblem();
    EXPECT_NE(problem, "");
    EXPECT_INPUT_ERROR((void)db.load(), (dir / "bad.facetmap").string());
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------ migrations

TEST(MapDatabaseSchema, UpgradeRunsAllStepsOrNone) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  saveMapDatabase(randomMap(1), path);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const std::vector<schema::Migration> steps = {
      {1, "local models get a colour", "ALTER TABLE local_model ADD COLUMN colour TEXT NOT NULL DEFAULT ''"},
      {2, "a broken step", "UPDATE no_such_table SET x = 1"},
  };
  EXPECT_INPUT_ERROR(schema::upgrade(db, 1, 3, steps, path.string()), path.string(),
                     "cannot upgrade schema version 1 to 3 (the file is unchanged): step 2 -> 3 (a broken step) failed");
  EXPECT_INPUT_ERROR(schema::upgrade(db, 1, 4, {steps[0]}, path.string()), "no step from schema version 2");
  sqlite3_close(db);
  EXPECT_EQ(sqlScalar(path, "PRAGMA user_version"), "1");
  EXPECT_EQ(sqlScalar(path, "SELECT count(*) FROM pragma_table_info('local_model') WHERE name = 'colour'"), "0");
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  schema::upgrade(db, 1, 2, steps, path.string());
  sqlite3_close(db);
  EXPECT_EQ(sqlScalar(path, "PRAGMA user_version"), "2");
  EXPECT_EQ(sqlScalar(path, "SELECT count(*) FROM pragma_table_info('local_model') WHERE name = 'colour'"), "1");
  EXPECT_TRUE(schema::migrations().empty()) << "version 1 is the first; add a test per real step";
  // This Facet has no step from 0: an unfinished database is refused clearly.
  sqlExec(path, "PRAGMA user_version = 0");
  EXPECT_INPUT_ERROR(MapDatabase::open(path), "cannot upgrade schema version 0 to 1", "no step from schema version 0");
}

// ------------------------------------------------------------ full disk

// The child writes with a 64 KiB file-size limit (SIGXFSZ ignored, so the
// write fails with EFBIG or short instead of killing it): a big edit cannot
// reach the -wal, a whole save cannot reach PATH.tmp.
TEST(MapDatabaseErrors, FileSizeLimitLeavesTheMapAsItWas) {
  TempDir dir;
  const fs::path path = dir / "m.facetmap";
  const Map s0 = randomMap(2);
  saveMapDatabase(s0, path);
  Map big = s0;
  for (int k = 0; k < 400; ++k) big.models[0].surfaces.push_back(big.models[0].surfaces[0]);
  const std::string edit = inChild([&] {
    limitFileSize(64 << 10);
    MapDatabase db = MapDatabase::open(path);
    db.commitEdit("grow", "x", {change(s0, big, 0)});
  });
  EXPECT_NE(edit.find(path.string() + ": cannot save the edit (the map is as it was): "), std::string::npos) << edit;
  EXPECT_TRUE(edit.find("the disk is full") != std::string::npos ||
              edit.find("writing to the disk failed") != std::string::npos)
      << edit;
  const std::string save = inChild([&] {
    limitFileSize(64 << 10);
    saveMapDatabase(big, path);
  });
  EXPECT_NE(save.find(path.string() + ": cannot save the map (the old map is untouched): "), std::string::npos) << save;
  MapDatabase db = MapDatabase::open(path);
  EXPECT_EQ(db.integrityProblem(), "");
  expectSameMap(s0, db.load());
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

// A real full file system: a 1 MiB tmpfs (needs root and mount rights;
// skipped elsewhere).
TEST(MapDatabaseErrors, FullDiskLeavesTheMapAsItWas) {
  TempDir dir;
  const fs::path mnt = dir / "tiny";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "); the file-size limit test covers this";
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const fs::path path = mnt / "m.facetmap";
  const Map s0 = randomMap(2);
  saveMapDatabase(s0, path);
  Map big = s0;
  for (int k = 0; k < 2000; ++k) big.models[0].surfaces.push_back(big.models[0].surfaces[0]);  // ~2 MB
  {
    MapDatabase db = MapDatabase::open(path);
    EXPECT_INPUT_ERROR(db.commitEdit("grow", "x", {change(s0, big, 0)}), path.string(),
                       "cannot save the edit (the map is as it was): the disk is full");
    expectSameMap(s0, db.load());
  }
  EXPECT_INPUT_ERROR(saveMapDatabase(big, path), path.string(), "cannot save the map (the old map is untouched)",
                     "the disk is full");
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  MapDatabase db = MapDatabase::open(path);
  EXPECT_EQ(db.integrityProblem(), "");
  expectSameMap(s0, db.load());
}

}  // namespace
}  // namespace facet::maps
