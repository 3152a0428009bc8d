#include "ossl.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <random>

namespace mimic::security::ossl {

std::string last_error() {
  std::string out;
  unsigned long e = 0;
  while ((e = ERR_get_error()) != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    if (!out.empty()) out += "; ";
    out += buf;
  }
  return out;
}

Expected<std::string> read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fail(path + ": " + std::strerror(errno));
  std::string data;
  char buf[8192];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      return fail(path + ": " + std::strerror(err));
    }
    if (n == 0) break;
    data.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return data;
}

Expected<void> write_file(const std::string& path, const std::string& data, unsigned mode) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    return fail(path + ": exists and is not a regular file (a symbolic link is never followed)");
  std::random_device rd;
  const std::string tmp = path + ".tmp" + std::to_string(rd());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC,
                        static_cast<mode_t>(mode));
  if (fd < 0) return fail(tmp + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return fail(tmp + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  // the umask may have narrowed the mode on creation; the file gets exactly `mode`
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0 || ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(tmp + ": " + std::strerror(err));
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return fail(path + ": " + std::strerror(err));
  }
  return {};
}

Expected<void> make_dirs(const std::string& path, unsigned mode) {
  std::string sofar;
  size_t pos = 0;
  while (pos != std::string::npos) {
    pos = path.find('/', pos + 1);
    sofar = path.substr(0, pos);
    if (sofar.empty()) continue;
    struct stat st {};
    if (::lstat(sofar.c_str(), &st) == 0) {
      if (S_ISLNK(st.st_mode) && pos == std::string::npos)
        return fail(sofar + ": is a symbolic link (not followed)");
      continue;
    }
    if (::mkdir(sofar.c_str(), static_cast<mode_t>(mode)) != 0 && errno != EEXIST)
      return fail(sofar + ": " + std::strerror(errno));
  }
  return {};
}

namespace {
Expected<Bio> file_bio(const std::string& path) {
  auto data = read_file(path);
  if (!data) return fail(data.error().message);
  Bio b(BIO_new(BIO_s_mem()));
  BIO_write(b.get(), data->data(), static_cast<int>(data->size()));
  return b;
}
std::string bio_string(BIO* b) {
  BUF_MEM* mem = nullptr;
  BIO_get_mem_ptr(b, &mem);
  return mem != nullptr ? std::string(mem->data, mem->length) : std::string();
}
}  // namespace

Expected<Cert> load_cert(const std::string& path) {
  auto b = file_bio(path);
  if (!b) return fail(b.error().message);
  Cert c(PEM_read_bio_X509(b->get(), nullptr, nullptr, nullptr));
  if (!c) return fail(path + ": not a PEM X.509 certificate (" + last_error() + ")");
  return c;
}

Expected<Key> load_key(const std::string& path) {
  auto b = file_bio(path);
  if (!b) return fail(b.error().message);
  Key k(PEM_read_bio_PrivateKey(b->get(), nullptr, nullptr, nullptr));
  if (!k) return fail(path + ": not an unencrypted PEM private key (" + last_error() + ")");
  return k;
}

Expected<Crl> load_crl(const std::string& path) {
  auto b = file_bio(path);
  if (!b) return fail(b.error().message);
  Crl c(PEM_read_bio_X509_CRL(b->get(), nullptr, nullptr, nullptr));
  if (!c) return fail(path + ": not a PEM certificate revocation list (" + last_error() + ")");
  return c;
}

std::string pem(const X509* cert) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509(b.get(), cert);
  return bio_string(b.get());
}
std::string pem(const EVP_PKEY* key) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_PrivateKey(b.get(), key, nullptr, nullptr, 0, nullptr, nullptr);
  return bio_string(b.get());
}
std::string pem(const X509_CRL* crl) {
  Bio b(BIO_new(BIO_s_mem()));
  PEM_write_bio_X509_CRL(b.get(), const_cast<X509_CRL*>(crl));
  return bio_string(b.get());
}

std::string subject(const X509* cert) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return bio_string(b.get());
}

int64_t epoch_seconds(const ASN1_TIME* t) {
  struct tm tm {};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return 0;
  return static_cast<int64_t>(timegm(&tm));
}

std::string iso_utc(int64_t epoch_s) {
  const auto t = static_cast<time_t>(epoch_s);
  struct tm tm {};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

Expected<std::string> smime_sign(const std::string& text, X509* signer, EVP_PKEY* key) {
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Pkcs7 p7(PKCS7_sign(signer, key, nullptr, in.get(), flags));
  if (!p7) return fail("S/MIME signing failed: " + last_error());
  Bio out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1)
    return fail("S/MIME writing failed: " + last_error());
  return bio_string(out.get());
}

Expected<std::string> smime_verify(const std::string& smime, X509* ca) {
  Bio in(BIO_new_mem_buf(smime.data(), static_cast<int>(smime.size())));
  BIO* content_raw = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) return fail("not an S/MIME signed document (" + last_error() + ")");
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    return fail(
        "signature does not verify against the permissions CA (tampered, or signed by "
        "another CA): " +
        last_error());
  return bio_string(out.get());
}

}  // namespace mimic::security::ossl
