#include "server/store/postgres_run_notices.h"

#include <pqxx/pqxx>

#include <chrono>
#include <utility>

#include <spdlog/spdlog.h>

#include "server/store/postgres_errors.h"

namespace rollout::server {

class PostgresRunNotices::Receiver final : public pqxx::notification_receiver {
 public:
  Receiver(pqxx::connection_base& c, const std::function<void(const RunNotice&)>& deliver)
      : pqxx::notification_receiver(c, kRunNoticeChannel), deliver_(deliver) {}
  void operator()(const std::string& payload, int) override {
    if (auto notice = ParseRunNotice(payload)) deliver_(*notice);
  }

 private:
  const std::function<void(const RunNotice&)>& deliver_;
};

void NotifyRunIn(pqxx::transaction_base& tx, const RunNotice& notice) {
  tx.exec_params("SELECT pg_notify($1, $2)", kRunNoticeChannel, FormatRunNotice(notice));
}

PostgresRunNotices::PostgresRunNotices(DbUri uri, std::function<void(const RunNotice&)> deliver)
    : uri_(std::move(uri)), deliver_(std::move(deliver)), senders_(uri_.target, 1) {}

ServiceResult<std::unique_ptr<PostgresRunNotices>> PostgresRunNotices::Open(
    const std::string& uri, std::function<void(const RunNotice&)> deliver) {
  auto parsed = ParseDbUri(uri, "database URI");
  if (!parsed.ok()) return parsed.error();
  if (parsed->kind != DbUri::Kind::kPostgres) {
    return ServiceError::Invalid("not a PostgreSQL URI: " + parsed->display);
  }
  std::unique_ptr<PostgresRunNotices> notices(
      new PostgresRunNotices(*parsed, std::move(deliver)));
  if (!notices->Connect()) {
    return ServiceError::Unavailable("cannot listen for other replicas' notices on " +
                                     parsed->display);
  }
  notices->thread_ = std::thread([n = notices.get()] { n->Listen(); });
  return notices;
}

PostgresRunNotices::~PostgresRunNotices() { StopListening(); }

void PostgresRunNotices::StopListening() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool PostgresRunNotices::Connect() {
  try {
    receiver_.reset();
    listening_ = std::make_unique<pqxx::connection>(uri_.target);
    receiver_ = std::make_unique<Receiver>(*listening_, deliver_);
    return true;
  } catch (const std::exception& e) {
    receiver_.reset();
    listening_.reset();
    spdlog::warn("{}", uri_.Scrub(std::string("replica notices: cannot listen: ") + e.what()));
    return false;
  }
}

void PostgresRunNotices::Listen() {
  while (!stop_) {
    if (!listening_) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      if (stop_ || !Connect()) continue;
      RunNotice resync;
      resync.kind = RunNotice::Kind::kResync;
      deliver_(resync);
    }
    try {
      // Wakes at least every 0.2 s to see stop_.
      listening_->await_notification(0, 200'000);
    } catch (const std::exception& e) {
      spdlog::warn("{}", uri_.Scrub(std::string("replica notices: connection lost: ") + e.what()));
      receiver_.reset();
      listening_.reset();
    }
  }
  receiver_.reset();
  listening_.reset();
}

ServiceResult<Done> PostgresRunNotices::Send(const RunNotice& notice) {
  try {
    auto lease = senders_.Acquire();
    pqxx::nontransaction tx(lease.get());
    NotifyRunIn(tx, notice);
    return Done{};
  } catch (...) {
    return CurrentPostgresFailure("replica notices: send", uri_).error;
  }
}

}  // namespace rollout::server
