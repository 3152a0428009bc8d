#pragma once
// OpenSSL 3 behind owning pointers, and the few file operations every part of mimic_security uses.
#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <memory>
#include <string>

#include "mimic/core/expected.hpp"

namespace mimic::security::ossl {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Crl = std::unique_ptr<X509_CRL, Deleter<X509_CRL, X509_CRL_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

// The newest OpenSSL error as text ("" if none), and the queue cleared.
std::string last_error();

// Whole-file reads; the error names the file and the reason.
Expected<std::string> read_file(const std::string& path);
// Writes `data` to `path` atomically (a new file in the same directory, renamed over), with
// `mode`; never follows a symbolic link at `path` or at the temporary name (O_EXCL | O_NOFOLLOW).
Expected<void> write_file(const std::string& path, const std::string& data, unsigned mode);
// mkdir -p with `mode` for the directories it creates; refuses a symbolic link on the way.
Expected<void> make_dirs(const std::string& path, unsigned mode);

Expected<Cert> load_cert(const std::string& path);
Expected<Key> load_key(const std::string& path);
Expected<Crl> load_crl(const std::string& path);
std::string pem(const X509* cert);
std::string pem(const EVP_PKEY* key);
std::string pem(const X509_CRL* crl);

// "CN=x,O=y" in RFC 2253 order as both vendors' permissions documents expect it.
std::string subject(const X509* cert);
// Seconds since the epoch of an ASN1_TIME.
int64_t epoch_seconds(const ASN1_TIME* t);
// "2027-12-23T10:00:00" (UTC), the form of a permissions document's validity.
std::string iso_utc(int64_t epoch_s);

// S/MIME clear-signed (multipart/signed, text/plain content) as `openssl smime -sign -text` writes
// it: what both vendors' Access-Permissions plugins read.
Expected<std::string> smime_sign(const std::string& text, X509* signer, EVP_PKEY* key);
// The signed text, if `smime` is signed by `ca`; else the reason.
Expected<std::string> smime_verify(const std::string& smime, X509* ca);

}  // namespace mimic::security::ossl
