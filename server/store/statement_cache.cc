#include "server/store/statement_cache.h"

namespace rollout::server {

StatementCache::Use StatementCache::Prepare(const std::string& sql) {
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    it = statements_.emplace(sql, std::make_unique<SQLite::Statement>(db_, sql)).first;
  } else {
    it->second->tryReset();
    it->second->clearBindings();
  }
  return Use(*it->second);
}

CachedTransaction::CachedTransaction(StatementCache& cache) : cache_(cache) {
  cache_.Prepare("BEGIN IMMEDIATE")->exec();
}

CachedTransaction::~CachedTransaction() {
  if (done_) return;
  try {
    cache_.Prepare("ROLLBACK")->exec();
  } catch (...) {
    // Nothing to do: SQLite has rolled the transaction back itself (an I/O error, a full disk).
  }
}

void CachedTransaction::commit() {
  cache_.Prepare("COMMIT")->exec();
  done_ = true;
}

}  // namespace rollout::server
