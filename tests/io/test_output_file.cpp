// The checked, all-or-nothing output files (io/output_file.hpp): an atomic file appears only
// on commit, an output set changes together or not at all, a full disk or a folder in the
// way is an error naming the file, a link or a FIFO in the way is refused, and an append
// file keeps its header and journal.
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "command_support.hpp"
#include "file_size_limit.hpp"
#include "test_files.hpp"
#include "softpinch/io/output_file.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;
using namespace softpinch::io;

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

bool partial_left(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".partial") return true;
  return false;
}

// An OutputError of a write past the file-size limit (the disk full, file_size_limit.hpp):
// one line naming FILE (a .partial, or a journal), saying which limit it ran into.
void expect_too_large(const OutputError& e, const fs::path& file) {
  const std::string what = e.what();
  EXPECT_EQ(e.error_number(), EFBIG) << what;
  EXPECT_NE(what.find("cannot write " + file.string() + ": File too large (past the largest file allowed: the "
                      "file-size limit, ulimit -f,"),
            std::string::npos)
      << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
}

TEST(AtomicFile, AppearsOnlyOnCommit) {
  const fs::path dir = fresh_dir("commit");
  put(dir / "a.txt", "old");
  {
    AtomicFile f(dir / "a.txt");
    f << "new " << std::string(200000, 'x');  // past the buffer: some bytes reach the .partial early
    EXPECT_EQ(read_file(dir / "a.txt"), "old");
    EXPECT_TRUE(fs::exists(dir / "a.txt.partial"));
    f.commit();
  }
  EXPECT_EQ(read_file(dir / "a.txt").substr(0, 4), "new ");
  EXPECT_EQ(fs::file_size(dir / "a.txt"), 200004u);
  EXPECT_FALSE(partial_left(dir));
}

TEST(AtomicFile, AnUncommittedFileLeavesTheOldOneAndNoPartial) {
  const fs::path dir = fresh_dir("abandon");
  put(dir / "a.txt", "old");
  {
    AtomicFile f(dir / "a.txt");
    f << "new";
    f.close();
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old");
  EXPECT_FALSE(partial_left(dir));
}

// The disk full after two bytes of the new file.
TEST(AtomicFile, AFullDiskThrowsNamingTheFile) {
  const fs::path dir = fresh_dir("full");
  put(dir / "a.txt", "old");
  try {
    const FileSizeLimit full(2);
    AtomicFile f(dir / "a.txt");
    f << "new";
    f.commit();  // the small write reaches the disk only here
    FAIL() << "no error on a full disk";
  } catch (const OutputError& e) {
    expect_too_large(e, dir / "a.txt.partial");
  }
  EXPECT_EQ(read_file(dir / "a.txt"), "old");
  EXPECT_FALSE(partial_left(dir));
}

TEST(AtomicFile, AFolderInPlaceOfTheFileIsRefusedUpFront) {
  const fs::path dir = fresh_dir("folder");
  fs::create_directories(dir / "a.txt");
  EXPECT_THROW(AtomicFile(dir / "a.txt"), OutputError);
  EXPECT_FALSE(partial_left(dir));
}

// A .partial or a journal planted as a link, to a file outside the folder or to a device
// (/dev/full would fail a write: the refusal comes before any), or as a FIFO: refused in one
// line, the link and its target untouched, no block on the FIFO.
TEST(AtomicFile, APartialThatIsALinkOrAFifoIsRefused) {
  const fs::path dir = fresh_dir("planted");
  const fs::path precious = dir.parent_path() / "precious.txt";
  put(precious, "precious");
  for (const fs::path& target : {precious, fs::path("/dev/null"), fs::path("/dev/full")})
    for (const std::string name : {"a.txt.partial", "samples.csv"}) {
      fs::create_symlink(target, dir / name);
      try {
        if (name == "samples.csv") AppendFile(dir / name, "i,x");
        else AtomicFile(dir / "a.txt");
        ADD_FAILURE() << "a link at " << name << " to " << target << " was opened";
      } catch (const OutputError& e) {
        EXPECT_EQ(std::string(e.what()), symlink_refusal((dir / name).string())) << target;
        EXPECT_EQ(e.error_number(), ELOOP) << target;
      }
      EXPECT_EQ(fs::read_symlink(dir / name), target);
      EXPECT_EQ(read_file(precious), "precious");
      fs::remove(dir / name);
    }
  EXPECT_FALSE(fs::exists(dir / "a.txt"));
  ASSERT_EQ(::mkfifo((dir / "a.txt.partial").c_str(), 0600), 0);
  try {
    AtomicFile f(dir / "a.txt");
    FAIL() << "a FIFO at the .partial was opened";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.txt.partial is not a regular file (a FIFO"), std::string::npos)
        << e.what();
  }
  ASSERT_EQ(::mkfifo((dir / "samples.csv").c_str(), 0600), 0);
  EXPECT_THROW(AppendFile(dir / "samples.csv", "i,x"), OutputError);
}

TEST(OutputSet, FilesChangeTogetherOrNotAtAll) {
  const fs::path dir = fresh_dir("set");
  put(dir / "a.csv", "old a");
  put(dir / "b.json", "old b");
  {
    const FileSizeLimit full(8);  // a fits, b does not
    OutputSet set;
    set.add(dir / "a.csv") << "new a";
    set.add(dir / "b.json") << "new b, past the limit";
    try {
      set.commit();
      ADD_FAILURE() << "no error on a full disk";
    } catch (const OutputError& e) {
      expect_too_large(e, dir / "b.json.partial");
    }
  }
  // b failed, so a, although complete, was not renamed either.
  EXPECT_EQ(read_file(dir / "a.csv"), "old a");
  EXPECT_EQ(read_file(dir / "b.json"), "old b");
  EXPECT_FALSE(partial_left(dir));

  OutputSet set;
  set.add(dir / "a.csv") << "new a";
  set.add(dir / "b.json") << "new b";
  set.commit();
  EXPECT_EQ(read_file(dir / "a.csv"), "new a");
  EXPECT_EQ(read_file(dir / "b.json"), "new b");
}

TEST(OutputSet, RetiredAndDiscardedFiles) {
  const fs::path dir = fresh_dir("retire");
  put(dir / "old.png", "stale");
  put(dir / "keep.png", "kept");
  {
    OutputSet set;
    set.retire(dir / "old.png");
    set.add(dir / "a.csv") << "a";
    set.abandon();  // an abandoned set removes nothing
  }
  EXPECT_TRUE(fs::exists(dir / "old.png"));
  OutputSet set;
  set.retire(dir / "old.png");
  set.retire(dir / "never_there.png");
  AtomicFile& png = set.add(dir / "keep.png");
  png << "not drawn";
  set.discard(png);
  set.add(dir / "a.csv") << "a";
  set.commit();
  EXPECT_FALSE(fs::exists(dir / "old.png"));
  EXPECT_EQ(read_file(dir / "keep.png"), "kept");
  EXPECT_EQ(read_file(dir / "a.csv"), "a");
  EXPECT_FALSE(partial_left(dir));
}

TEST(AppendFile, HeaderJournalAndACutLastLine) {
  const fs::path dir = fresh_dir("append");
  const fs::path p = dir / "samples.csv";
  {
    AppendFile f(p, "i,x");
    f.append("0,1.5\n1,2.5\n");
    f.sync();
    f.append("2,3.5\n");  // not synced: dropped by the destructor
  }
  EXPECT_EQ(read_file(p), "i,x\n0,1.5\n1,2.5\n");
  put(p, "i,x\n0,1.5\n1,2.");  // a kill cut the last row short
  {
    AppendFile f(p, "i,x");
    EXPECT_EQ(read_file(p), "i,x\n0,1.5\n");
    f.append("1,2.5\n");
    f.close();
  }
  EXPECT_EQ(read_file(p), "i,x\n0,1.5\n1,2.5\n");
  put(p, "i,y\n0,1\n");
  EXPECT_THROW(AppendFile(p, "i,x"), OutputError);
  put(p, "i,");  // even the header was cut short: start again
  {
    AppendFile f(p, "i,x");
  }
  EXPECT_EQ(read_file(p), "i,x\n");
}

// The disk full under a journal's rows, and under a new journal's header: an error naming
// the file; what was synced before stays, and the row cut short is dropped on reopening.
TEST(AppendFile, AFullDiskThrows) {
  const fs::path dir = fresh_dir("append_full");
  const fs::path p = dir / "samples.csv";
  {
    AppendFile f(p, "i,x");
    f.append("0,1\n");
    f.sync();
  }
  {
    const FileSizeLimit full(10);  // "i,x\n0,1\n" and two bytes more
    AppendFile f(p, "i,x");
    f.append("1,2\n2,3\n");
    try {
      f.sync();
      ADD_FAILURE() << "no error on a full disk";
    } catch (const OutputError& e) {
      expect_too_large(e, p);
    }
    EXPECT_EQ(read_file(p), "i,x\n0,1\n1,");
  }
  try {
    const FileSizeLimit full(2);
    AppendFile f(dir / "new.csv", "i,x");
    ADD_FAILURE() << "no error on a full disk";
  } catch (const OutputError& e) {
    expect_too_large(e, dir / "new.csv");
  }
  AppendFile(p, "i,x").close();
  EXPECT_EQ(read_file(p), "i,x\n0,1\n");
  AppendFile(dir / "new.csv", "i,x").close();
  EXPECT_EQ(read_file(dir / "new.csv"), "i,x\n");
}

}  // namespace
