#include "redis_cache.h"

#include <hiredis/hiredis.h>
#include <sys/time.h>

#include <algorithm>
#include <charconv>

namespace grasp::server {
namespace {

using Clock = std::chrono::steady_clock;

timeval to_timeval(std::chrono::milliseconds ms) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
  return tv;
}

bool parse_int(std::string_view text, int lo, int hi, int& out) {
  int v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size()) return false;
  if (v < lo || v > hi) return false;
  out = v;
  return true;
}

struct ReplyDeleter {
  void operator()(redisReply* r) const { freeReplyObject(r); }
};
using Reply = std::unique_ptr<redisReply, ReplyDeleter>;

/// Writes on Redis happen after the answer; on stop, pending ones get this long to finish.
constexpr std::chrono::milliseconds kStopDrain{1000};

}  // namespace

std::optional<RedisAddress> parse_redis_url(const std::string& url, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<RedisAddress> {
    if (error) *error = why + " (expected redis://host[:port][/db], got \"" + url + "\")";
    return std::nullopt;
  };
  constexpr std::string_view kScheme = "redis://";
  if (url.rfind(kScheme, 0) != 0) return fail("must start with redis://");
  std::string_view rest = std::string_view(url).substr(kScheme.size());
  if (rest.find('@') != std::string_view::npos) {
    return fail("credentials in the URL are not supported: run Redis on a private network");
  }
  RedisAddress a;
  if (const auto slash = rest.find('/'); slash != std::string_view::npos) {
    const std::string_view db = rest.substr(slash + 1);
    if (!db.empty() && !parse_int(db, 0, 1000000, a.db))
      return fail("the database must be a number");
    rest = rest.substr(0, slash);
  }
  std::string_view host = rest;
  if (!rest.empty() && rest.front() == '[') {  // [IPv6]:port
    const auto close = rest.find(']');
    if (close == std::string_view::npos) return fail("an IPv6 address needs its closing ]");
    host = rest.substr(1, close - 1);
    rest = rest.substr(close + 1);
    if (!rest.empty() && (rest.front() != ':' || !parse_int(rest.substr(1), 1, 65535, a.port))) {
      return fail("the port must be in [1, 65535]");
    }
  } else if (const auto colon = rest.rfind(':'); colon != std::string_view::npos) {
    host = rest.substr(0, colon);
    if (!parse_int(rest.substr(colon + 1), 1, 65535, a.port)) {
      return fail("the port must be in [1, 65535]");
    }
  }
  if (host.empty()) return fail("the host is missing");
  a.host = std::string(host);
  return a;
}

RedisCache::Conn::~Conn() {
  if (ctx) redisFree(ctx);
}

RedisCache::RedisCache(RedisOptions options, StateLog on_state)
    : options_(std::move(options)),
      on_state_(std::move(on_state)),
      prefix_("graspd:v" + std::to_string(kRedisFormat) + ":"),
      backoff_(options_.backoff_min) {
  stats_.enabled = true;
  thread_ = std::thread([this] { run(); });
}

RedisCache::~RedisCache() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::string RedisCache::key(const std::string& contour_hash) const {
  return prefix_ + contour_hash;
}

RedisCache::ConnPtr RedisCache::connect(std::string* error) const {
  const timeval tv = to_timeval(options_.timeout);
  redisContext* raw =
      redisConnectWithTimeout(options_.address.host.c_str(), options_.address.port, tv);
  if (!raw) {
    *error = "cannot allocate a Redis context";
    return nullptr;
  }
  auto conn = std::make_unique<Conn>(raw);
  if (raw->err) {
    *error = raw->errstr;
    return nullptr;
  }
  if (redisSetTimeout(raw, tv) != REDIS_OK) {
    *error = "cannot set the socket timeout";
    return nullptr;
  }
  Reply r(static_cast<redisReply*>(options_.address.db != 0
                                       ? redisCommand(raw, "SELECT %d", options_.address.db)
                                       : redisCommand(raw, "PING")));
  if (!r) {
    *error = raw->errstr;
    return nullptr;
  }
  if (r->type == REDIS_REPLY_ERROR) {
    *error = std::string(r->str, r->len);
    return nullptr;
  }
  return conn;
}

RedisCache::ConnPtr RedisCache::acquire() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!up_) {
      ++stats_.skipped;
      return nullptr;
    }
    if (!idle_.empty()) {
      ConnPtr c = std::move(idle_.back());
      idle_.pop_back();
      return c;
    }
  }
  std::string error;
  ConnPtr c = connect(&error);
  if (!c) failed(error);
  return c;
}

void RedisCache::release(ConnPtr conn) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (up_ && idle_.size() < options_.idle_connections) idle_.push_back(std::move(conn));
}

void RedisCache::failed(const std::string& error) {
  bool went_down = false;
  std::vector<ConnPtr> closing;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.errors;
    if (up_) {
      up_ = false;
      went_down = true;
      ++stats_.outages;
      next_attempt_ = Clock::now() + backoff_;
      closing.swap(idle_);
      stats_.skipped += queue_.size();
      queue_.clear();
    }
  }
  wake_.notify_all();
  written_.notify_all();
  closing.clear();  // redisFree outside the lock
  if (went_down && on_state_) on_state_(false, error);
}

std::optional<std::string> RedisCache::get(const std::string& contour_hash) {
  ConnPtr conn = acquire();
  if (!conn) return std::nullopt;
  const std::string k = key(contour_hash);
  Reply r(static_cast<redisReply*>(redisCommand(conn->ctx, "GET %b", k.data(), k.size())));
  if (!r) {
    const std::string error = conn->ctx->errstr;
    conn.reset();
    failed(error);
    return std::nullopt;
  }
  std::optional<std::string> out;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (r->type == REDIS_REPLY_STRING) {
      out.emplace(r->str, r->len);
      ++stats_.hits;
    } else if (r->type == REDIS_REPLY_NIL) {
      ++stats_.misses;
    } else {
      ++stats_.errors;  // WRONGTYPE, LOADING, ...: the connection itself is fine
    }
  }
  release(std::move(conn));
  return out;
}

void RedisCache::put(const std::string& contour_hash, std::shared_ptr<const std::string> value) {
  enqueue({key(contour_hash), std::move(value), {}});
}

void RedisCache::similar_add(const std::string& index, const std::string& field,
                             std::string value) {
  enqueue({prefix_ + index, std::make_shared<const std::string>(std::move(value)), field});
}

void RedisCache::enqueue(Write w) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (w.value->size() > options_.max_value_bytes) {
      ++stats_.too_large;
      return;
    }
    if (!up_) {
      ++stats_.skipped;
      return;
    }
    if (queue_.size() >= options_.write_queue) {
      ++stats_.writes_dropped;
      return;
    }
    queue_.push_back(std::move(w));
  }
  wake_.notify_one();
}

std::vector<std::pair<std::string, std::string>> RedisCache::similar_members(
    const std::string& index) {
  std::vector<std::pair<std::string, std::string>> out;
  ConnPtr conn = acquire();
  if (!conn) return out;
  const std::string k = prefix_ + index;
  Reply r(static_cast<redisReply*>(redisCommand(conn->ctx, "HGETALL %b", k.data(), k.size())));
  if (!r) {
    const std::string error = conn->ctx->errstr;
    conn.reset();
    failed(error);
    return out;
  }
  if (r->type == REDIS_REPLY_ARRAY) {
    for (std::size_t k2 = 0; k2 + 1 < r->elements; k2 += 2) {
      const redisReply* f = r->element[k2];
      const redisReply* v = r->element[k2 + 1];
      if (f->type == REDIS_REPLY_STRING && v->type == REDIS_REPLY_STRING)
        out.emplace_back(std::string(f->str, f->len), std::string(v->str, v->len));
    }
  } else {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.errors;  // WRONGTYPE and the like: the connection itself is fine
  }
  release(std::move(conn));
  return out;
}

bool RedisCache::wait_written(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return written_.wait_for(lock, timeout, [this] { return queue_.empty() && !writing_; });
}

void RedisCache::count_bad_value() {
  const std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.errors;
}

RedisStats RedisCache::stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  RedisStats s = stats_;
  s.up = up_;
  s.write_queue = queue_.size();
  return s;
}

bool RedisCache::write_one(Conn& conn, const Write& w) {
  const auto ttl = static_cast<long long>(options_.ttl.count());
  Reply r;
  if (w.field.empty()) {
    r.reset(static_cast<redisReply*>(redisCommand(conn.ctx, "SET %b %b EX %lld", w.key.data(),
                                                  w.key.size(), w.value->data(), w.value->size(),
                                                  ttl)));
  } else {
    r.reset(static_cast<redisReply*>(redisCommand(conn.ctx, "HSET %b %b %b", w.key.data(),
                                                  w.key.size(), w.field.data(), w.field.size(),
                                                  w.value->data(), w.value->size())));
    if (r && r->type != REDIS_REPLY_ERROR) {
      r.reset(static_cast<redisReply*>(
          redisCommand(conn.ctx, "EXPIRE %b %lld", w.key.data(), w.key.size(), ttl)));
    }
  }
  if (!r) return false;
  const std::lock_guard<std::mutex> lock(mutex_);
  if (r->type == REDIS_REPLY_ERROR) {
    ++stats_.errors;  // OOM and the like: this write is lost, the connection is fine
  } else {
    ++stats_.writes;
  }
  return true;
}

void RedisCache::health_check(ConnPtr& writer) {
  std::string error;
  if (!writer) writer = connect(&error);
  if (writer) {
    Reply r(static_cast<redisReply*>(redisCommand(writer->ctx, "PING")));
    if (r) return;
    error = writer->ctx->errstr;
    writer.reset();
  }
  failed(error);
}

bool RedisCache::try_reconnect() {
  std::string error;
  ConnPtr c = connect(&error);
  bool logged_down = false, came_up = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (c) {
      up_ = true;
      came_up = true;
      ever_up_ = true;
      backoff_ = options_.backoff_min;
      idle_.push_back(std::move(c));
    } else {
      ++stats_.errors;
      if (!ever_up_ && stats_.outages == 0) {  // the first attempt after start: log it once
        ++stats_.outages;
        logged_down = true;
      }
      next_attempt_ = Clock::now() + backoff_;
      backoff_ = std::min(backoff_ * 2, options_.backoff_max);
    }
  }
  const std::string where = "redis://" + options_.address.host + ":" +
                            std::to_string(options_.address.port) + "/" +
                            std::to_string(options_.address.db);
  if (came_up && on_state_) on_state_(true, where);
  if (logged_down && on_state_) on_state_(false, error + " (" + where + ")");
  return came_up;
}

void RedisCache::run() {
  ConnPtr writer;
  std::unique_lock<std::mutex> lock(mutex_);
  std::optional<Clock::time_point> give_up;
  for (;;) {
    if (stopping_) {
      if (!give_up) give_up = Clock::now() + kStopDrain;
      if (!up_ || queue_.empty() || Clock::now() >= *give_up) break;
    }
    if (!up_) {
      writer.reset();
      if (Clock::now() >= next_attempt_) {
        lock.unlock();
        try_reconnect();
        lock.lock();
      } else {
        wake_.wait_until(lock, next_attempt_, [this] { return stopping_; });
      }
      continue;
    }
    if (queue_.empty()) {
      written_.notify_all();
      if (!wake_.wait_for(lock, options_.health_interval,
                          [this] { return stopping_ || !queue_.empty() || !up_; })) {
        lock.unlock();
        health_check(writer);
        lock.lock();
      }
      continue;
    }
    Write w = std::move(queue_.front());
    queue_.pop_front();
    writing_ = true;
    lock.unlock();
    std::string error;
    if (!writer) writer = connect(&error);
    if (writer && !write_one(*writer, w)) {
      error = writer->ctx->errstr;
      writer.reset();
    }
    const bool ok = writer != nullptr;
    if (!ok) failed(error);
    lock.lock();
    writing_ = false;
    if (queue_.empty()) written_.notify_all();
  }
  writing_ = false;
  written_.notify_all();
}

std::unique_ptr<RedisCache> make_redis_cache(const Config& config, RedisCache::StateLog on_state) {
  if (config.redis.empty()) return nullptr;
  std::string error;
  auto address = parse_redis_url(config.redis, &error);
  if (!address) return nullptr;  // parse_config refused it already
  RedisOptions o;
  o.address = *address;
  o.timeout = std::chrono::milliseconds(config.redis_timeout_ms);
  o.ttl = std::chrono::seconds(config.redis_ttl_s);
  o.max_value_bytes = config.redis_max_value_bytes;
  return std::make_unique<RedisCache>(std::move(o), std::move(on_state));
}

}  // namespace grasp::server
