// The image media type table (api/src/media_type.cpp): what each Content-Type claims, which raw
// bodies graspd takes as images, and graspctl's extension mapping.
#include "grasp/api/media_type.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace grasp::api {
namespace {

TEST(MediaType, TypesNamingADecodedFormatClaimIt) {
  struct Case {
    const char* type;
    ImageFormat format;
  };
  for (const Case& c :
       {Case{"image/png", ImageFormat::kPng}, Case{"image/jpeg", ImageFormat::kJpeg},
        Case{"image/jpg", ImageFormat::kJpeg}, Case{"IMAGE/JPG; q=1", ImageFormat::kJpeg},
        Case{"image/pjpeg", ImageFormat::kJpeg}, Case{"image/x-ms-bmp", ImageFormat::kBmp},
        Case{"image/tiff", ImageFormat::kTiff},
        Case{"image/x-portable-pixmap", ImageFormat::kPnm}}) {
    const DeclaredImageType d = classify_image_type(c.type);
    EXPECT_EQ(d.claim, ImageClaim::kFormat) << c.type;
    ASSERT_TRUE(d.format.has_value()) << c.type;
    EXPECT_EQ(*d.format, c.format) << c.type;
  }
  EXPECT_EQ(classify_image_type(" Image/JPG ; charset=binary").type, "image/jpg");
}

TEST(MediaType, UnstatedOctetStreamAndUnlistedImageTypesAreSniffed) {
  for (const char* t : {"", "application/octet-stream", "Application/Octet-Stream; x=1",
                        "image/x-citrix-jpeg", "image/x-foo"}) {
    const DeclaredImageType d = classify_image_type(t);
    EXPECT_EQ(d.claim, ImageClaim::kSniff) << t;
    EXPECT_FALSE(d.format.has_value()) << t;
  }
}

TEST(MediaType, UndecodedImageFormatsAndOtherTypesAreRefused) {
  for (const char* t : {"image/gif", "image/webp", "image/svg+xml", "image/avif"}) {
    EXPECT_EQ(classify_image_type(t).claim, ImageClaim::kUndecodable) << t;
    EXPECT_TRUE(is_image_body_type(t)) << t << ": the reader answers 415 naming the format";
  }
  for (const char* t : {"text/plain", "application/json", "multipart/form-data", "video/mp4"}) {
    EXPECT_EQ(classify_image_type(t).claim, ImageClaim::kNotImage) << t;
    EXPECT_FALSE(is_image_body_type(t)) << t;
  }
  EXPECT_TRUE(is_image_body_type("application/octet-stream"));
  EXPECT_TRUE(is_image_body_type("image/jpg"));
}

TEST(MediaType, ExtensionsMapToTheMainTypeOfTheirFormat) {
  EXPECT_EQ(image_media_type_for_path("a/b/part.JPG"), "image/jpeg");
  EXPECT_EQ(image_media_type_for_path("x.jpeg"), "image/jpeg");
  EXPECT_EQ(image_media_type_for_path("x.png"), "image/png");
  EXPECT_EQ(image_media_type_for_path("x.tif"), "image/tiff");
  EXPECT_EQ(image_media_type_for_path("x.pbm"), "image/x-portable-bitmap");
  EXPECT_EQ(image_media_type_for_path("x.pgm"), "image/x-portable-graymap");
  EXPECT_EQ(image_media_type_for_path("x.ppm"), "image/x-portable-pixmap");
  EXPECT_EQ(image_media_type_for_path("x.gif"), "application/octet-stream") << "not decoded";
  EXPECT_EQ(image_media_type_for_path("scan"), "application/octet-stream");
  EXPECT_EQ(image_media_type_for_path("dir.d/.hidden"), "application/octet-stream");
}

TEST(MediaType, TheTableHasEachTypeOnceAndEveryExtensionClaimsItsOwnType) {
  std::set<std::string_view> types;
  for (const ImageMediaType& t : image_media_types()) {
    EXPECT_TRUE(types.insert(t.type).second) << t.type;
    EXPECT_TRUE(t.type.starts_with("image/")) << t.type;
    std::string_view list = t.extensions;
    while (t.format && !list.empty()) {
      const auto space = list.find(' ');
      const std::string ext(list.substr(0, space));
      EXPECT_EQ(image_media_type_for_path("f" + ext), t.type) << ext;
      if (space == std::string_view::npos) break;
      list.remove_prefix(space + 1);
    }
  }
  for (const char* main : {"image/png", "image/jpeg", "image/bmp", "image/tiff"})
    EXPECT_NE(supported_image_types().find(main), std::string::npos) << main;
}

}  // namespace
}  // namespace grasp::api
