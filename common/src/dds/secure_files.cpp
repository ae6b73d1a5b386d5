// The certificate set of a secure participant (DdsOptions::secure), checked with OpenSSL
// before Fast DDS loads it: Fast DDS 2.9 says little when a file is wrong (a null participant,
// and a log line that may not name the file), so the reason and the file are found here.
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "flockmap/dds/participant.hpp"

namespace flockmap::dds {

namespace {

template <class T, void (*F)(T*)>
struct Free {
  void operator()(T* p) const { F(p); }
};
void free_bio(BIO* b) { BIO_free_all(b); }
using X509Ptr = std::unique_ptr<X509, Free<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Free<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Free<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Free<X509_STORE_CTX, X509_STORE_CTX_free>>;
using BioPtr = std::unique_ptr<BIO, Free<BIO, free_bio>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Free<PKCS7, PKCS7_free>>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "not in the expected format";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

// "" if `path` is a readable regular file, else why not.
std::string readable(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return path + ": no such file";
  if (!std::filesystem::is_regular_file(path, ec)) return path + ": not a regular file";
  std::ifstream f(path);
  if (!f) return path + ": cannot be read";
  return "";
}

X509Ptr load_cert(const std::string& path, std::string& why) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  X509Ptr c(in ? PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!c) why = path + ": not a PEM certificate (" + openssl_error() + ")";
  return c;
}

std::string time_text(const ASN1_TIME* t) {
  BioPtr out(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(out.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// "" if `c` is valid now, else why not.
std::string valid_now(const X509* c, const std::string& path) {
  if (X509_cmp_current_time(X509_get0_notBefore(c)) > 0) {
    return path + ": the certificate is not valid yet (not before " +
           time_text(X509_get0_notBefore(c)) + ")";
  }
  if (X509_cmp_current_time(X509_get0_notAfter(c)) < 0) {
    return path + ": the certificate has expired (not after " + time_text(X509_get0_notAfter(c)) +
           ")";
  }
  return "";
}

StorePtr store_of(X509* ca) {
  StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

// "" if the S/MIME file `path` is signed by the certificate in `store`.
std::string signed_by(const std::string& path, X509_STORE* store, const std::string& ca_path) {
  BioPtr in(BIO_new_file(path.c_str(), "r"));
  BIO* content = nullptr;
  Pkcs7Ptr p7(in ? SMIME_read_PKCS7(in.get(), &content) : nullptr);
  BioPtr content_owner(content);
  if (!p7) return path + ": not an S/MIME signed document (" + openssl_error() + ")";
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store, content, out.get(), PKCS7_TEXT) != 1) {
    return path + ": its signature does not verify against the permissions CA " + ca_path + " (" +
           openssl_error() + ")";
  }
  return "";
}

}  // namespace

SecureFiles secure_files(const std::string& dir, const std::string& name) {
  const std::filesystem::path d(dir);
  return {(d / "identity_ca.pem").string(),   (d / "permissions_ca.pem").string(),
          (d / "governance.p7s").string(),    (d / (name + ".cert.pem")).string(),
          (d / (name + ".key.pem")).string(), (d / (name + ".permissions.p7s")).string()};
}

std::string check_secure_files(const std::string& dir, const std::string& name) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return dir + ": not a folder of certificates";
  const SecureFiles f = secure_files(dir, name);
  for (const std::string* p :
       {&f.identity_ca, &f.permissions_ca, &f.governance, &f.cert, &f.key, &f.permissions}) {
    if (std::string why = readable(*p); !why.empty()) {
      return why + " (participant " + name + "; scripts/make-certs.sh makes a set)";
    }
  }
  std::string why;
  X509Ptr ca = load_cert(f.identity_ca, why);
  if (!ca) return why;
  if (why = valid_now(ca.get(), f.identity_ca); !why.empty()) return why;
  X509Ptr pca = load_cert(f.permissions_ca, why);
  if (!pca) return why;
  if (why = valid_now(pca.get(), f.permissions_ca); !why.empty()) return why;
  X509Ptr cert = load_cert(f.cert, why);
  if (!cert) return why;
  if (why = valid_now(cert.get(), f.cert); !why.empty()) return why;
  {
    StorePtr store = store_of(ca.get());
    // A revocation list beside them (make-certs.sh --revoke), as PKI-DH will read it.
    const std::string crl_path = (std::filesystem::path(dir) / "identity_crl.pem").string();
    if (std::filesystem::is_regular_file(crl_path, ec)) {
      BioPtr in(BIO_new_file(crl_path.c_str(), "r"));
      X509_CRL* crl = in ? PEM_read_bio_X509_CRL(in.get(), nullptr, nullptr, nullptr) : nullptr;
      if (crl == nullptr) return crl_path + ": not a PEM revocation list (" + openssl_error() + ")";
      X509_STORE_add_crl(store.get(), crl);
      X509_CRL_free(crl);
      X509_STORE_set_flags(store.get(), X509_V_FLAG_CRL_CHECK);
    }
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      return f.cert + ": does not verify against the identity CA " + f.identity_ca + " (" +
             X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) + ")";
    }
  }
  {
    BioPtr in(BIO_new_file(f.key.c_str(), "r"));
    KeyPtr key(in ? PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!key) return f.key + ": not a PEM private key (" + openssl_error() + ")";
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      return f.key + ": not the key of the certificate " + f.cert;
    }
  }
  StorePtr pstore = store_of(pca.get());
  if (why = signed_by(f.governance, pstore.get(), f.permissions_ca); !why.empty()) return why;
  if (why = signed_by(f.permissions, pstore.get(), f.permissions_ca); !why.empty()) return why;
  return "";
}

}  // namespace flockmap::dds
