// crypto_cost [MESSAGES] [BYTES]: what the cryptography of one secure RTPS message costs on
// this machine, in the OpenSSL calls Fast DDS 2.9's builtin AES-GCM-GMAC plugin makes per
// message (docs/SECURITY.md, "What --secure costs"), beside the same work done with what
// OpenSSL 3 offers to avoid repeating it:
//
//   session key    a receiver derives the sender's session key for every message it decodes
//                  (HMAC-SHA256 through a fresh EVP_PKEY mac key and EVP_DigestSign*); the
//                  sender, once per 32 messages
//   gcm, per call  a fresh EVP_CIPHER_CTX initialised with EVP_aes_256_gcm() (OpenSSL 3 looks
//                  the cipher up again each time), then BYTES encrypted and the tag taken
//   gcm, fetched   the same with the cipher fetched once (EVP_CIPHER_fetch) and one context
//                  reused: the floor for the same encryption
//
// Prints the median over 5 batches of MESSAGES (default 20000) of each, in microseconds per
// call, with progress. Measures; asserts nothing. Built and run by bench/crypto_cost.sh.
#include <openssl/evp.h>
#include <openssl/rand.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double median_us(const char* what, int n, const std::function<void()>& once) {
  std::vector<double> batches;
  for (int b = 0; b < 5; ++b) {
    const auto start = Clock::now();
    for (int i = 0; i < n; ++i) once();
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    batches.push_back(us / n);
    std::fprintf(stderr, "  %s: batch %d of 5, %.2f us per call\n", what, b + 1, us / n);
  }
  std::sort(batches.begin(), batches.end());
  return batches[2];
}

std::array<unsigned char, 32> key, salt;
std::array<unsigned char, 12> iv;
std::vector<unsigned char> plain, out;
unsigned char tag[16];
volatile unsigned char sink = 0;

void session_key() {
  // HMAC-SHA256(master key, "SessionKey" | salt | session id), as the plugin derives it.
  unsigned char source[10 + 32 + 4] = {'S', 'e', 's', 's', 'i', 'o', 'n', 'K', 'e', 'y'};
  std::copy(salt.begin(), salt.end(), source + 10);
  EVP_PKEY* k = EVP_PKEY_new_mac_key(EVP_PKEY_HMAC, nullptr, key.data(), 32);
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EVP_DigestSignInit(ctx, nullptr, EVP_sha256(), nullptr, k);
  EVP_DigestSignUpdate(ctx, source, sizeof source);
  unsigned char mac[32];
  size_t len = sizeof mac;
  EVP_DigestSignFinal(ctx, mac, &len);
  EVP_MD_CTX_free(ctx);
  EVP_PKEY_free(k);
  sink = sink ^ mac[0];
}

void gcm(EVP_CIPHER_CTX* ctx, const EVP_CIPHER* cipher) {
  int n = 0, f = 0;
  EVP_EncryptInit_ex(ctx, cipher, nullptr, key.data(), iv.data());
  EVP_EncryptUpdate(ctx, out.data(), &n, plain.data(), static_cast<int>(plain.size()));
  EVP_EncryptFinal_ex(ctx, out.data() + n, &f);
  EVP_CIPHER_CTX_ctrl(ctx, EVP_CTRL_GCM_GET_TAG, 16, tag);
  sink = sink ^ tag[0];
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int bytes = argc > 2 ? std::atoi(argv[2]) : 200;
  if (n < 1 || bytes < 1) {
    std::fprintf(stderr, "usage: crypto_cost [MESSAGES] [BYTES]\n");
    return 2;
  }
  RAND_bytes(key.data(), 32);
  RAND_bytes(salt.data(), 32);
  RAND_bytes(iv.data(), 12);
  plain.assign(static_cast<std::size_t>(bytes), 0x5a);
  out.assign(plain.size() + 32, 0);

  const double hmac = median_us("session key", n, session_key);
  const double per_call = median_us("gcm, per call", n, [] {
    EVP_CIPHER_CTX* ctx = EVP_CIPHER_CTX_new();
    gcm(ctx, EVP_aes_256_gcm());
    EVP_CIPHER_CTX_free(ctx);
  });
  EVP_CIPHER* fetched = EVP_CIPHER_fetch(nullptr, "AES-256-GCM", nullptr);
  EVP_CIPHER_CTX* reused = EVP_CIPHER_CTX_new();
  const double floor = median_us("gcm, fetched", n, [&] { gcm(reused, fetched); });
  EVP_CIPHER_CTX_free(reused);
  EVP_CIPHER_free(fetched);

  std::printf("%d-byte messages, medians of 5 batches of %d, microseconds per call:\n", bytes, n);
  std::printf("  session key (HMAC-SHA256, fresh key object)   %7.2f\n", hmac);
  std::printf("  AES-256-GCM, context and cipher per call      %7.2f\n", per_call);
  std::printf("  AES-256-GCM, cipher fetched once, context kept %6.2f\n", floor);
  std::printf("  a message decoded (session key + GCM per call) %6.2f, with the floor's GCM and "
              "no key derivation %.2f\n",
              hmac + per_call, floor);
  return 0;
}
