#pragma once
// An SQLite VFS shim for fault injection (STYLE.md 14): it wraps the default VFS and forwards
// every call, except that an armed fault makes the Nth write, fsync or read of a database or WAL
// file (counted from the moment of arming) and the `times - 1` after it return a chosen error
// instead of reaching the disk. SQLITE_FULL on writes is a full disk, SQLITE_IOERR_* a failing
// device, SQLITE_CORRUPT on reads a page the device returned wrong.
//
// Use: `FaultVfs::Name()` as SqliteStoreOptions::vfs; `Arm(...)` before the operation to hit;
// `Disarm()` to let the disk recover. Registration is once per process and the shim is inert
// while disarmed, so connections of other stores in the same process are unaffected.
#include <sqlite3.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace rollout::test {

enum class FaultOp { kWrite, kSync, kRead };

// Which files a fault counts: the main database, its WAL, or both.
enum class FaultFile { kAny, kMainDb, kWal };

class FaultVfs {
 public:
  static constexpr int kForever = std::numeric_limits<int>::max();

  static const char* Name() {
    Instance();
    return "rollout_fault";
  }

  // The `nth` (1-based) matching operation from now fails with `code`, and so do the next
  // `times - 1` ones (kForever: until Disarm, like a disk that stays full). With
  // `this_thread_only`, only operations of the calling thread count (a fault aimed at one store
  // call is then not taken by a concurrent reader).
  static void Arm(FaultOp op, int nth, int code, int times = 1, FaultFile file = FaultFile::kAny,
                  bool this_thread_only = false) {
    FaultVfs& v = Instance();
    std::lock_guard lock(v.mutex_);
    v.thread_only_ = this_thread_only;
    v.thread_ = std::this_thread::get_id();
    v.op_ = op;
    v.file_ = file;
    v.code_ = code;
    v.skip_ = nth - 1;
    v.remaining_ = times;
    v.armed_ = true;
  }
  static void Disarm() {
    FaultVfs& v = Instance();
    std::lock_guard lock(v.mutex_);
    v.armed_ = false;
  }
  // How many faults were injected since the process started.
  static std::int64_t injected() { return Instance().injected_.load(); }

 private:
  struct ShimFile {
    sqlite3_file base;   // base.pMethods = the shim's methods
    sqlite3_file* real;  // the wrapped file, allocated right after this struct
    FaultFile kind;
  };

  static FaultVfs& Instance() {
    static FaultVfs v;
    return v;
  }

  FaultVfs() {
    real_ = sqlite3_vfs_find(nullptr);
    if (real_ == nullptr) throw std::runtime_error("fault VFS: no default SQLite VFS");
    vfs_ = *real_;
    vfs_.zName = "rollout_fault";
    vfs_.pNext = nullptr;
    vfs_.szOsFile = static_cast<int>(sizeof(ShimFile)) + real_->szOsFile;
    vfs_.pAppData = this;
    vfs_.xOpen = &FaultVfs::Open;
    if (sqlite3_vfs_register(&vfs_, /*makeDflt=*/0) != SQLITE_OK) {
      throw std::runtime_error("fault VFS: sqlite3_vfs_register failed");
    }
  }

  // Returns the error to inject for this operation, or SQLITE_OK.
  int Check(FaultOp op, FaultFile kind) {
    std::lock_guard lock(mutex_);
    if (!armed_ || op != op_) return SQLITE_OK;
    if (file_ != FaultFile::kAny && file_ != kind) return SQLITE_OK;
    if (kind == FaultFile::kAny) return SQLITE_OK;  // journals, temp files: never
    if (thread_only_ && std::this_thread::get_id() != thread_) return SQLITE_OK;
    if (skip_ > 0) {
      --skip_;
      return SQLITE_OK;
    }
    if (remaining_ != kForever && --remaining_ == 0) armed_ = false;
    injected_.fetch_add(1);
    return code_;
  }

  static FaultVfs& From(sqlite3_vfs* vfs) { return *static_cast<FaultVfs*>(vfs->pAppData); }
  static ShimFile* Shim(sqlite3_file* f) { return reinterpret_cast<ShimFile*>(f); }

  static int Open(sqlite3_vfs* vfs, const char* name, sqlite3_file* file, int flags,
                  int* out_flags) {
    FaultVfs& self = From(vfs);
    ShimFile* shim = Shim(file);
    shim->real = reinterpret_cast<sqlite3_file*>(reinterpret_cast<char*>(file) + sizeof(ShimFile));
    shim->kind = (flags & SQLITE_OPEN_MAIN_DB) != 0 ? FaultFile::kMainDb
                 : (flags & SQLITE_OPEN_WAL) != 0   ? FaultFile::kWal
                                                    : FaultFile::kAny;
    const int rc = self.real_->xOpen(self.real_, name, shim->real, flags, out_flags);
    if (shim->real->pMethods == nullptr) {
      file->pMethods = nullptr;  // SQLite then does not call xClose
      return rc;
    }
    self.BuildMethods(shim->real->pMethods);
    file->pMethods = &self.methods_;
    return rc;
  }

  void BuildMethods(const sqlite3_io_methods* real) {
    std::lock_guard lock(methods_mutex_);
    if (methods_ready_) return;
    methods_ = *real;
    methods_.xClose = [](sqlite3_file* f) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xClose(r);
    };
    methods_.xRead = [](sqlite3_file* f, void* buf, int n, sqlite3_int64 off) {
      ShimFile* s = Shim(f);
      if (int rc = Instance().Check(FaultOp::kRead, s->kind); rc != SQLITE_OK) return rc;
      return s->real->pMethods->xRead(s->real, buf, n, off);
    };
    methods_.xWrite = [](sqlite3_file* f, const void* buf, int n, sqlite3_int64 off) {
      ShimFile* s = Shim(f);
      if (int rc = Instance().Check(FaultOp::kWrite, s->kind); rc != SQLITE_OK) return rc;
      return s->real->pMethods->xWrite(s->real, buf, n, off);
    };
    methods_.xTruncate = [](sqlite3_file* f, sqlite3_int64 size) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xTruncate(r, size);
    };
    methods_.xSync = [](sqlite3_file* f, int flags) {
      ShimFile* s = Shim(f);
      if (int rc = Instance().Check(FaultOp::kSync, s->kind); rc != SQLITE_OK) return rc;
      return s->real->pMethods->xSync(s->real, flags);
    };
    methods_.xFileSize = [](sqlite3_file* f, sqlite3_int64* size) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xFileSize(r, size);
    };
    methods_.xLock = [](sqlite3_file* f, int level) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xLock(r, level);
    };
    methods_.xUnlock = [](sqlite3_file* f, int level) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xUnlock(r, level);
    };
    methods_.xCheckReservedLock = [](sqlite3_file* f, int* out) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xCheckReservedLock(r, out);
    };
    methods_.xFileControl = [](sqlite3_file* f, int op, void* arg) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xFileControl(r, op, arg);
    };
    methods_.xSectorSize = [](sqlite3_file* f) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xSectorSize(r);
    };
    methods_.xDeviceCharacteristics = [](sqlite3_file* f) {
      sqlite3_file* r = Shim(f)->real;
      return r->pMethods->xDeviceCharacteristics(r);
    };
    if (real->iVersion >= 2) {
      methods_.xShmMap = [](sqlite3_file* f, int pg, int sz, int extend, void volatile** out) {
        sqlite3_file* r = Shim(f)->real;
        return r->pMethods->xShmMap(r, pg, sz, extend, out);
      };
      methods_.xShmLock = [](sqlite3_file* f, int offset, int n, int flags) {
        sqlite3_file* r = Shim(f)->real;
        return r->pMethods->xShmLock(r, offset, n, flags);
      };
      methods_.xShmBarrier = [](sqlite3_file* f) {
        sqlite3_file* r = Shim(f)->real;
        r->pMethods->xShmBarrier(r);
      };
      methods_.xShmUnmap = [](sqlite3_file* f, int del) {
        sqlite3_file* r = Shim(f)->real;
        return r->pMethods->xShmUnmap(r, del);
      };
    }
    if (real->iVersion >= 3) {
      // Memory-mapped reads would bypass xRead: refuse them, so every read is counted.
      methods_.xFetch = [](sqlite3_file*, sqlite3_int64, int, void** out) {
        *out = nullptr;
        return SQLITE_OK;
      };
      methods_.xUnfetch = [](sqlite3_file* f, sqlite3_int64 off, void* p) {
        sqlite3_file* r = Shim(f)->real;
        return r->pMethods->xUnfetch(r, off, p);
      };
    }
    methods_ready_ = true;
  }

  sqlite3_vfs* real_ = nullptr;
  sqlite3_vfs vfs_{};
  std::mutex methods_mutex_;
  bool methods_ready_ = false;
  sqlite3_io_methods methods_{};

  std::mutex mutex_;
  bool armed_ = false;
  FaultOp op_ = FaultOp::kWrite;
  FaultFile file_ = FaultFile::kAny;
  int code_ = SQLITE_OK;
  int skip_ = 0;
  int remaining_ = 0;
  bool thread_only_ = false;
  std::thread::id thread_;
  std::atomic<std::int64_t> injected_{0};
};

}  // namespace rollout::test
