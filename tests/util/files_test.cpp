// lgl/util/files: whole reads, and outputs that are complete or absent, also for devices and FIFOs.
#include "lgl/util/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "../common/files.hpp"
#include "lgl/util/error.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) { return lgl::test::fresh_dir("lgl_files_", name); }
using lgl::test::slurp;

// The InputError message of `fn`, or "" if it throws none.
template <class F>
std::string input_error(F&& fn) {
  try {
    fn();
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

// The message of a failed write (std::runtime_error that is not an InputError), or "".
template <class F>
std::string write_error(F&& fn) {
  try {
    fn();
  } catch (const lgl::InputError&) {
    return "";
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// A pid that is not running: that of a child that has exited and been reaped (-1 if fork or wait failed).
pid_t exited_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  return child > 0 && ::waitpid(child, &status, 0) == child ? child : -1;
}

}  // namespace

TEST(Files, WriteReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path d = fresh_dir("write");
  const std::string p = (d / "out.csv").string();
  lgl::write_file_atomically(p, "old\n");
  lgl::write_file_atomically(p, "new content\n", /*durable=*/true);
  EXPECT_EQ(slurp(p), "new content\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);  // no out.csv.tmp
  EXPECT_EQ(lgl::read_file(p), "new content\n");
}

// A replaced file keeps its mode from the first byte on (the results file's 0600 was 0644 between the rename and
// the caller's chmod); a new one gets 0644 less the umask.
TEST(Files, AReplacedFileKeepsItsMode) {
  const fs::path d = fresh_dir("mode");
  const std::string p = (d / "out.csv").string();
  lgl::write_file_atomically(p, "old\n");
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  lgl::AtomicFile f(p);
  f.write("new\n");
  struct stat temporary {};
  ASSERT_EQ(::stat(f.write_path().c_str(), &temporary), 0);
  EXPECT_EQ(temporary.st_mode & 07777, 0600u);
  f.commit();
  EXPECT_EQ(fs::status(p).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(slurp(p), "new\n");
}

// A read-only file is replaced with its mode, but its temporary stays the owner's to write by name until
// commit(): ffmpeg opens the GIF's temporary by name and got EACCES when an old demo.gif was 0444. The other
// bits are the old file's from the start (0440 gives 0640, never 0644).
TEST(Files, AReadOnlyFileIsReplacedAndItsTemporaryWritableByNameUntilCommit) {
  const fs::path d = fresh_dir("read_only_mode");
  for (const auto& [old_mode, while_written] : {std::pair{0444u, 0644u}, std::pair{0440u, 0640u}, std::pair{0400u, 0600u}}) {
    const std::string p = (d / "demo.gif").string();
    lgl::write_file_atomically(p, "old\n");
    ASSERT_EQ(::chmod(p.c_str(), old_mode), 0);
    lgl::AtomicFile f(p, ".part");
    struct stat temporary {};
    ASSERT_EQ(::stat(f.write_path().c_str(), &temporary), 0);
    EXPECT_EQ(temporary.st_mode & 07777, while_written) << std::oct << old_mode;
    std::ofstream(f.write_path(), std::ios::binary) << "new\n";  // by name, as ffmpeg
    f.commit();
    struct stat committed {};
    ASSERT_EQ(::stat(p.c_str(), &committed), 0);
    EXPECT_EQ(committed.st_mode & 07777, old_mode);
    EXPECT_EQ(slurp(p), "new\n");
    fs::remove(p);
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 0);  // no temporary left
}

// The same as a user whom the modes bind (root ignores them): as root, in a child that has become nobody.
TEST(Files, AReadOnlyFileIsReplacedByANonRootProducerWritingByName) {
  const fs::path d = fresh_dir("read_only_by_name");
  const uid_t nobody = 65534;
  if (::geteuid() == 0 && ::chown(d.c_str(), nobody, nobody) != 0) GTEST_SKIP() << "cannot give the folder to nobody";
  const std::string failed = lgl::test::in_unprivileged_child([&]() -> std::string {
    const std::string p = (d / "demo.gif").string();
    lgl::write_file_atomically(p, "old\n");
    if (::chmod(p.c_str(), 0444) != 0) return "chmod";
    lgl::AtomicFile f(p, ".part");
    const int fd = ::open(f.write_path().c_str(), O_WRONLY | O_TRUNC);
    if (fd < 0) return "open the temporary by name";  // the EACCES ffmpeg got
    if (::write(fd, "new\n", 4) != 4 || ::close(fd) != 0) return "write the temporary";
    f.commit();
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0 || (st.st_mode & 07777) != 0444) return "the committed file's mode";
    return slurp(p) == "new\n" ? "" : "the committed file's content";
  });
  EXPECT_EQ(failed, "");
}

TEST(Files, BadOutputPathsAreInputErrorsAndCreateNothing) {
  const fs::path d = fresh_dir("bad_out");
  fs::create_directories(d / "sub");
  const std::string onto_dir = input_error([&] { lgl::write_file_atomically((d / "sub").string(), "x"); });
  EXPECT_NE(onto_dir.find((d / "sub").string() + ": cannot write: is a directory"), std::string::npos) << onto_dir;
  const std::string no_folder = input_error([&] { lgl::write_file_atomically((d / "nope" / "f.txt").string(), "x"); });
  EXPECT_NE(no_folder.find("does not exist"), std::string::npos) << no_folder;
  EXPECT_NE(input_error([&] { lgl::check_output_path((d / "sub").string()); }), "");
  EXPECT_EQ(input_error([&] { lgl::check_output_path((d / "new.txt").string()); }), "");
}

TEST(Files, ADeviceIsWrittenToNotReplaced) {
  // /dev/full accepts no data: the write fails (an I/O error, not bad input) naming it, and it stays a device
  const std::string full = write_error([] { lgl::write_file_atomically("/dev/full", "data\n"); });
  EXPECT_NE(full.find("/dev/full: cannot write: No space left on device"), std::string::npos) << full;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  lgl::write_file_atomically("/dev/null", "data\n");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST(Files, ASymlinkIsWrittenThroughAndStaysALink) {
  // like /dev/stdout -> /proc/self/fd/1 while stdout is a regular file
  const fs::path d = fresh_dir("link");
  std::ofstream(d / "target.csv") << "old";
  fs::create_symlink(d / "target.csv", d / "out.csv");
  lgl::write_file_atomically((d / "out.csv").string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(d / "out.csv"));
  EXPECT_EQ(slurp(d / "target.csv"), "new\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 2);  // the target replaced by rename
}

TEST(Files, AFifoReceivesTheContentAndStaysAFifo) {
  const fs::path d = fresh_dir("fifo");
  const fs::path fifo = d / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = slurp(fifo); });
  lgl::write_file_atomically(fifo.string(), "through the pipe\n");
  reader.join();
  EXPECT_EQ(received, "through the pipe\n");
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(Files, AFailedRenameLeavesNoTemporary) {
  const fs::path d = fresh_dir("rename_fails");
  const std::string p = (d / "out.csv").string();
  lgl::AtomicFile f(p);
  std::ofstream(f.write_path()) << "whole";
  fs::create_directories(d / "out.csv" / "inside");  // the target became a non-empty directory meanwhile
  EXPECT_NE(write_error([&] { f.commit(); }).find("out.csv: cannot write"), std::string::npos);
  EXPECT_FALSE(fs::exists(f.write_path()));
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);  // only out.csv/
}

TEST(Files, AtomicFileRemovesItsTemporaryUnlessCommitted) {
  const fs::path d = fresh_dir("atomic");
  const std::string p = (d / "frame.png").string();
  {
    lgl::AtomicFile f(p, ".part");
    EXPECT_EQ(f.write_path().rfind(p + ".part.", 0), 0u);  // beside it, unique per process
    std::ofstream(f.write_path()) << "half";
  }  // no commit: as if the producer failed
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p + ".part"));
  {
    lgl::AtomicFile f(p, ".part");
    std::ofstream(f.write_path()) << "whole";
    f.commit();
  }
  EXPECT_EQ(slurp(p), "whole");
  EXPECT_FALSE(fs::exists(p + ".part"));
}

// append() writes in chunks through the temporary: nothing at the path until commit, the chunks in order
// after it, and nothing left behind without a commit.
TEST(Files, AppendedChunksAppearWholeAtTheCommitOnly) {
  const fs::path d = fresh_dir("append");
  const std::string p = (d / "trace.csv").string();
  std::ofstream(p) << "old";
  {
    lgl::AtomicFile f(p);
    f.append("frame,x\n");
    f.append(std::string(3 << 20, 'a'));  // larger than any buffer on the way
    f.append("\nend\n");
    EXPECT_EQ(slurp(p), "old");  // the old file until the commit
    EXPECT_EQ(fs::file_size(f.write_path()), 8u + (3u << 20) + 5u);
    f.commit();
  }
  const std::string content = slurp(p);
  EXPECT_EQ(content.size(), 8u + (3u << 20) + 5u);
  EXPECT_EQ(content.substr(0, 8), "frame,x\n");
  EXPECT_EQ(content.substr(content.size() - 5), "\nend\n");
  {
    lgl::AtomicFile f(p);
    f.append("half");
  }  // no commit: as if the run failed
  EXPECT_EQ(slurp(p).size(), content.size());
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().filename(), "trace.csv") << e.path();
}

// Two writers of one path in one process (as two of one pid in two PID namespaces) get temporaries of their
// own: they used to share "<path>.tmp.<pid>", and the second removed the first's.
TEST(Files, TwoWritersOfOnePidHaveTheirOwnTemporaries) {
  const fs::path d = fresh_dir("same_pid");
  const std::string p = (d / "trace.csv").string();
  lgl::AtomicFile first(p), second(p);
  EXPECT_NE(first.write_path(), second.write_path());
  first.append("first\n");
  second.append("second\n");
  first.commit();
  EXPECT_EQ(slurp(p), "first\n");
  second.commit();
  EXPECT_EQ(slurp(p), "second\n");
}

// The temporary stays locked while its AtomicFile lives, also after write() and append(): another lgl takes
// an unlocked temporary for an orphan and removes it (review 17: write() made a new file and the lock stayed
// on the removed one, so a writer in another PID namespace removed the temporary before the commit).
TEST(Files, TheTemporaryStaysLockedAfterItIsWritten) {
  const fs::path d = fresh_dir("locked");
  const std::string p = (d / "results.jsonl").string();
  const auto locked_by_another = [](const std::string& file) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0;  // another open file description: a conflict
    ::close(fd);
    return locked;
  };
  lgl::AtomicFile written(p);
  EXPECT_TRUE(locked_by_another(written.write_path()));
  written.write("rows\n");
  EXPECT_TRUE(locked_by_another(written.write_path()));
  EXPECT_EQ(slurp(written.write_path()), "rows\n");
  written.write("fewer\n");  // written again: emptied first
  EXPECT_EQ(slurp(written.write_path()), "fewer\n");
  lgl::AtomicFile appended((d / "trace.csv").string());
  appended.append("a");
  appended.append("b");
  EXPECT_TRUE(locked_by_another(appended.write_path()));
  EXPECT_EQ(slurp(appended.write_path()), "ab");
  written.commit();
  EXPECT_EQ(slurp(p), "fewer\n");
}

TEST(Files, ReadFileNamesTheFileItCannotRead) {
  const fs::path d = fresh_dir("read");
  const std::string dir = input_error([&] { (void)lgl::read_file(d.string()); });
  EXPECT_NE(dir.find(d.string() + ": cannot read: is a directory"), std::string::npos) << dir;
  const std::string missing = input_error([&] { (void)lgl::read_file((d / "none.json").string()); });
  EXPECT_NE(missing.find("none.json: cannot read"), std::string::npos) << missing;
}

// A process killed before its destructor ran (SIGKILL, SIGINT) leaves "<file>.part.<pid>"; the next writer of
// that file removes it if the pid is gone, and keeps one of a live process (it may still be writing).
TEST(Files, AtomicFileRemovesTemporariesOfDeadProcessesOnly) {
  const fs::path d = fresh_dir("stale");
  const std::string p = (d / "demo.gif").string();
  const pid_t child = exited_pid();
  ASSERT_GT(child, 0);
  const std::string dead = p + ".part." + std::to_string(child);
  const std::string live = p + ".part." + std::to_string(::getppid());  // our parent runs
  const std::string other = (d / "other.gif.part.").string() + std::to_string(child);  // another file's, dead pid
  const std::string not_a_pid = p + ".part.x1";
  const std::string folder = p + ".part." + std::to_string(child) + "0";  // a folder named like one
  for (const std::string& f : {dead, live, other, not_a_pid}) std::ofstream(f) << "half";
  fs::create_directories(folder);
  {
    lgl::AtomicFile f(p, ".part");
    std::ofstream(f.write_path()) << "whole";
    f.commit();
  }
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(fs::exists(not_a_pid));
  EXPECT_TRUE(fs::exists(folder));
  EXPECT_EQ(slurp(p), "whole");
}

// A writer holds an flock on its temporary, so a temporary of a pid that does not run here (another host or
// PID namespace on a shared folder) is kept while its writer lives, and removed once it is gone.
TEST(Files, AtomicFileKeepsTheTemporaryOfALiveWriterElsewhere) {
  const fs::path d = fresh_dir("stale_locked");
  const std::string p = (d / "trace.csv").string();
  const pid_t child = exited_pid();
  ASSERT_GT(child, 0);
  const std::string elsewhere = p + ".tmp." + std::to_string(child);  // its pid is not ours to see
  std::ofstream(elsewhere) << "half";
  const int fd = ::open(elsewhere.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);  // as the writer elsewhere does (another open file description)
  lgl::write_file_atomically(p, "one");
  EXPECT_TRUE(fs::exists(elsewhere)) << "a locked temporary was removed";
  ::close(fd);  // the writer is gone
  lgl::write_file_atomically(p, "two");
  EXPECT_FALSE(fs::exists(elsewhere));
  EXPECT_EQ(slurp(p), "two");
}

// A file where a folder should be is named as such; it was reported as a folder that "does not exist".
TEST(Files, AFileOnThePathIsNamedAsNoDirectory) {
  const fs::path d = fresh_dir("file_on_path");
  std::ofstream(d / "afile") << "x";
  for (const fs::path& p : {d / "afile" / "x.csv", d / "afile" / "sub" / "x.csv"}) {
    const std::string e = input_error([&] { lgl::check_output_path(p.string()); });
    EXPECT_NE(e.find(p.string() + ": cannot write: '" + (d / "afile").string() + "' is not a directory"),
              std::string::npos) << e;
  }
  const std::string missing = input_error([&] { lgl::check_output_path((d / "nope" / "x.csv").string()); });
  EXPECT_NE(missing.find("folder '" + (d / "nope").string() + "' does not exist"), std::string::npos) << missing;
}

// A folder that takes no new file fails the check, not the write after a long run. As root every permission
// check passes, so there it is sysfs, which refuses new files to root too (skipped where neither applies).
TEST(Files, AFolderThatTakesNoFileIsAnInputError) {
  std::string ro;
  if (::geteuid() != 0) {
    const fs::path d = fresh_dir("read_only");
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    ro = d.string();
  } else if (fs::is_directory("/sys/kernel") && !std::ofstream("/sys/kernel/lgl_probe").good()) {
    ro = "/sys/kernel";
  }
  if (ro.empty()) GTEST_SKIP() << "no folder here refuses new files";
  const std::string p = ro + "/x.csv";
  const std::string check = input_error([&] { lgl::check_output_path(p); });
  EXPECT_NE(check.find(p + ": cannot write: folder '" + ro + "'"), std::string::npos) << check;
  const std::string atomic = input_error([&] { lgl::AtomicFile f(p, ".part"); });
  EXPECT_NE(atomic.find(p + ": cannot write"), std::string::npos) << atomic;
  // and the check leaves nothing behind where it can write
  const fs::path d = fresh_dir("probe");
  lgl::check_output_path((d / "x.csv").string());
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 0);
}

// A dangling link: its target is created (relative to the link's folder, through a chain of links too), and the
// link stays; it was replaced by a regular file. A target whose folder is missing is an input error.
TEST(Files, ADanglingSymlinkGetsItsTargetWritten) {
  const fs::path d = fresh_dir("dangling");
  fs::create_directories(d / "tgt");
  fs::create_directories(d / "links");
  fs::create_symlink("../tgt/new.csv", d / "links" / "one.csv");
  fs::create_symlink("links/one.csv", d / "two.csv");
  lgl::write_file_atomically((d / "two.csv").string(), "new\n");
  EXPECT_TRUE(fs::is_symlink(d / "two.csv"));
  EXPECT_TRUE(fs::is_symlink(d / "links" / "one.csv"));
  EXPECT_EQ(slurp(d / "tgt" / "new.csv"), "new\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "tgt"), fs::directory_iterator()), 1);  // no temporary
  fs::create_symlink("missing/new.csv", d / "nowhere.csv");
  const std::string e = input_error([&] { lgl::check_output_path((d / "nowhere.csv").string()); });
  EXPECT_NE(e.find("folder '" + (d / "missing").string() + "' (the target of the link '" + (d / "nowhere.csv").string() +
                   "') does not exist"), std::string::npos) << e;
  EXPECT_NE(input_error([&] { lgl::write_file_atomically((d / "nowhere.csv").string(), "x"); }), "");
  EXPECT_TRUE(fs::is_symlink(d / "nowhere.csv"));
  fs::create_symlink("loop.csv", d / "loop.csv");
  EXPECT_NE(input_error([&] { lgl::check_output_path((d / "loop.csv").string()); }).find("symbolic links"), std::string::npos);
}

// The folders an output needed are removed again unless kept, deepest first and only while empty; a folder
// that was there before is never removed.
TEST(Files, CreatedDirectoriesAreRemovedUnlessKept) {
  const fs::path d = fresh_dir("created");
  { lgl::CreatedDirectories made((d / "a" / "b" / "c").string()); EXPECT_TRUE(fs::is_directory(d / "a" / "b" / "c")); }
  EXPECT_FALSE(fs::exists(d / "a"));
  EXPECT_TRUE(fs::is_directory(d));
  {
    lgl::CreatedDirectories made((d / "a" / "b/").string());
    std::ofstream(d / "a" / "other.txt") << "x";  // "a" holds something else now: it stays, "b" goes
  }
  EXPECT_FALSE(fs::exists(d / "a" / "b"));
  EXPECT_TRUE(fs::exists(d / "a" / "other.txt"));
  { lgl::CreatedDirectories made((d / "a").string()); }  // existed: untouched
  EXPECT_TRUE(fs::is_directory(d / "a"));
  {
    lgl::CreatedDirectories made((d / "x" / "y").string());
    made.keep();
  }
  EXPECT_TRUE(fs::is_directory(d / "x" / "y"));
  // "." and ".." in the path: the folders themselves go (removing "n/./s/." failed and left "n")
  { lgl::CreatedDirectories made((d / "n" / "." / "s").string()); EXPECT_TRUE(fs::is_directory(d / "n" / "s")); }
  EXPECT_FALSE(fs::exists(d / "n"));
  { lgl::CreatedDirectories made((d / "m" / "w" / ".." / "s").string()); }
  EXPECT_FALSE(fs::exists(d / "m"));
  std::ofstream(d / "file") << "x";
  const std::string e = input_error([&] { lgl::CreatedDirectories made((d / "file" / "z").string()); });
  EXPECT_NE(e.find("cannot create directory '" + (d / "file" / "z").string() + "'"), std::string::npos) << e;
}

// An input is read up to its limit (kMaxInputBytes, 64 MiB, by default): a longer file, or an endless one
// (/dev/zero, which grew until std::bad_alloc), is an input error naming it; a file of the limit itself is read.
TEST(Files, AnInputLongerThanTheLimitIsAnInputErrorNamingIt) {
  const fs::path d = fresh_dir("limit");
  const std::string p = (d / "in.json").string();
  std::ofstream(p, std::ios::binary) << std::string(3u << 20, 'x');  // 3 MiB
  EXPECT_EQ(lgl::read_file(p, 3u << 20).size(), 3u << 20);
  EXPECT_EQ(input_error([&] { (void)lgl::read_file(p, 2u << 20); }), p + ": cannot read: larger than 2 MiB, the limit of an input");
  EXPECT_EQ(input_error([&] { (void)lgl::read_input(p, 2u << 20); }), p + ": cannot read: larger than 2 MiB, the limit of an input");
  EXPECT_EQ(input_error([] { (void)lgl::read_file("/dev/zero", 1u << 20); }),
            "/dev/zero: cannot read: larger than 1 MiB, the limit of an input");
  EXPECT_EQ(input_error([] { (void)lgl::read_file("/dev/zero"); }),  // the default
            "/dev/zero: cannot read: larger than 64 MiB, the limit of an input");
  EXPECT_EQ(lgl::kMaxInputBytes, std::size_t{64} << 20);
  // what read_file reported before still is
  EXPECT_EQ(input_error([&] { (void)lgl::read_file(d.string()); }), d.string() + ": cannot read: is a directory");
  EXPECT_EQ(input_error([&] { (void)lgl::read_file((d / "none").string()); }),
            (d / "none").string() + ": cannot read: No such file or directory");
  EXPECT_EQ(lgl::read_file("/dev/null"), "");
}
