// SHA-256 (poise/base/sha256.h): FIPS 180-4's test vectors, and Qt's implementation for every length across the
// padding's one- and two-block boundaries.
#include <QCryptographicHash>
#include <QtTest>
#include <string>

#include "poise/base/sha256.h"

class TestSha256 : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void standardVectors() {
    QCOMPARE(poise::sha256Hex(""), std::string("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
    QCOMPARE(poise::sha256Hex("abc"), std::string("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
    QCOMPARE(poise::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
             std::string("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));
    QCOMPARE(poise::sha256Hex(std::string(1000000, 'a')),
             std::string("cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"));
  }

  void agreesWithQtAtEveryLength() {
    std::string bytes;
    for (int n = 0; n <= 300; ++n) {
      const QByteArray q(bytes.data(), static_cast<qsizetype>(bytes.size()));
      QCOMPARE(QString::fromStdString(poise::sha256Hex(bytes)),
               QString::fromLatin1(QCryptographicHash::hash(q, QCryptographicHash::Sha256).toHex()));
      bytes += static_cast<char>((n * 37 + 11) & 0xff);  // every byte value, the high ones too
    }
  }
};

QTEST_GUILESS_MAIN(TestSha256)
#include "test_sha256.moc"
