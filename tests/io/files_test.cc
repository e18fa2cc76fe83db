// Output folders and files (files.h, docs/DESIGN.md §5): what knuckle writes never costs a user's
// data. Each reproducer of data loss found by probing the CLI is a test here or in tests/cli/safety_test.cc.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fixture.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

class OutputFolders : public ScratchTest {};

// Guards against: the target held a user's files; it was deleted.
TEST_F(OutputFolders, AFolderKnuckleDidNotWriteIsRefusedAndKeptWhole) {
  const fs::path d = dir_ / "d";
  fs::create_directories(d / "chapter");
  write_file(d / "thesis.tex", "x");
  write_file(d / "chapter" / "one.tex", "y");
  for (const std::string& target : std::vector<std::string>{d.string(), d.string() + "/", d.string() + "//"}) {
    try {
      write_folder_atomic(target, {{"trace.csv", "a\n"}}, "test");
      ADD_FAILURE() << target << " was replaced";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("thesis.tex"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("did not write"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read_file(d / "thesis.tex"), "x");
  EXPECT_EQ(read_file(d / "chapter" / "one.tex"), "y");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputFolders, ItsOwnEarlierOutputIsReplacedWholeButNotOnceAUserAddedAFile) {
  const fs::path d = dir_ / "run";
  write_folder_atomic(d.string(), {{"trace.csv", "one\n"}, {"summary.json", "{}\n"}}, "test");
  EXPECT_EQ(read_file(d / "trace.csv"), "one\n");
  EXPECT_NE(read_file(d / kOutputMarker).find("trace.csv"), std::string::npos);
  write_folder_atomic(d.string() + "/", {{"trace.csv", "two\n"}}, "test");  // a trailing slash is the same folder
  EXPECT_EQ(read_file(d / "trace.csv"), "two\n");
  EXPECT_FALSE(fs::exists(d / "summary.json"));  // replaced whole, not merged
  write_file(d / "notes.txt", "mine");
  EXPECT_THROW(write_folder_atomic(d.string(), {{"trace.csv", "three\n"}}, "test"), InputError);
  EXPECT_EQ(read_file(d / "trace.csv"), "two\n");
  EXPECT_EQ(read_file(d / "notes.txt"), "mine");
  // An empty folder may be used; a file where the folder should be is refused.
  fs::create_directories(dir_ / "empty");
  write_folder_atomic((dir_ / "empty").string(), {{"a", "b"}}, "test");
  EXPECT_EQ(read_file(dir_ / "empty" / "a"), "b");
  write_file(dir_ / "plain", "data");
  EXPECT_THROW(write_folder_atomic((dir_ / "plain").string(), {{"a", "b"}}, "test"), InputError);
  EXPECT_EQ(read_file(dir_ / "plain"), "data");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputFolders, TheCurrentFolderAndTheFoldersAboveItAreRefused) {
  const fs::path here = fs::current_path();
  fs::create_directories(dir_ / "a" / "b");
  write_file(dir_ / "a" / "keep", "k");
  fs::current_path(dir_ / "a" / "b");
  for (const std::string& target : std::vector<std::string>{".", "./", "..", "../", "../b", "/", (dir_ / "a").string()})
    EXPECT_THROW(check_output_folder(target), InputError) << target;
  fs::current_path(here);
  EXPECT_EQ(read_file(dir_ / "a" / "keep"), "k");
}

TEST_F(OutputFolders, AnUncommittedFolderLeavesNothing) {
  {
    OutputFolder out((dir_ / "x").string(), "test");
    out.write("a", "b");
    EXPECT_TRUE(fs::exists(out.path()));
  }
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(OutputFolders, AFileOutputNeverReplacesAFolderADeviceOrALink) {
  fs::create_directories(dir_ / "folder");
  write_file(dir_ / "folder" / "inside", "i");
  EXPECT_THROW(write_file_atomic((dir_ / "folder").string(), "x"), InputError);
  EXPECT_THROW(write_file_atomic((dir_ / "name/").string(), "x"), InputError);
  EXPECT_THROW(write_file_atomic("/dev/null", "x"), InputError);
  fs::create_symlink(dir_ / "folder" / "inside", dir_ / "link");
  EXPECT_THROW(write_file_atomic((dir_ / "link").string(), "x"), InputError);
  EXPECT_EQ(read_file(dir_ / "folder" / "inside"), "i");
  write_file_atomic((dir_ / "plain.csv").string(), "one");
  write_file_atomic((dir_ / "plain.csv").string(), "two");  // a regular file is replaced
  EXPECT_EQ(read_file(dir_ / "plain.csv"), "two");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

}  // namespace
